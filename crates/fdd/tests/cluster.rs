//! Integration tests of the clustering module (method.md §7 T11): separated blobs, elongated
//! blobs (GK against FCM), the GK volume constraint, determinism, relabelling, prediction and
//! bad input.

use fdd::cluster::{
    Algorithm, ClusterConfig, ClusterError, GkParams, adjusted_rand_index, cluster,
};
use fdd::{HardWeightRule, RegionWeights};
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// `n_per` samples around each centre with per-axis standard deviations `spread`; returns the
/// features and the true labels.
fn blobs(
    centres: &[Vec<f64>],
    spread: &[f64],
    n_per: usize,
    seed: u64,
) -> (DMatrix<f64>, Vec<usize>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let normal = Normal::new(0.0, 1.0).unwrap();
    let p = spread.len();
    let mut x = DMatrix::zeros(centres.len() * n_per, p);
    let mut labels = Vec::new();
    // Interleave the clusters so that no cluster is a contiguous block.
    for t in 0..centres.len() * n_per {
        let c = t % centres.len();
        for k in 0..p {
            x[(t, k)] = centres[c][k] + spread[k] * normal.sample(&mut rng);
        }
        labels.push(c);
    }
    (x, labels)
}

fn three_blobs() -> (DMatrix<f64>, Vec<usize>) {
    blobs(
        &[
            vec![0.0, 0.0, 5.0],
            vec![6.0, 1.0, 0.0],
            vec![-3.0, 7.0, 2.0],
        ],
        &[1.0, 1.0, 1.0],
        200,
        7,
    )
}

fn assert_rows_sum_to_one(u: &DMatrix<f64>) {
    for row in u.row_iter() {
        assert!((row.sum() - 1.0).abs() < 1e-12, "row sums to {}", row.sum());
        assert!(row.iter().all(|mu| (0.0..=1.0).contains(mu)));
    }
}

fn assert_non_increasing(history: &[f64]) {
    assert!(history.len() >= 2);
    for pair in history.windows(2) {
        assert!(
            pair[1] <= pair[0] * (1.0 + 1e-12),
            "J rose from {} to {}",
            pair[0],
            pair[1]
        );
    }
}

#[test]
fn fcm_finds_three_separated_blobs() {
    let (x, truth) = three_blobs();
    let result = cluster(&x, &ClusterConfig::fcm(3, 1)).unwrap();
    assert!(result.converged());
    assert!(adjusted_rand_index(result.labels(), &truth).unwrap() > 0.95);
    assert_rows_sum_to_one(result.memberships());
    assert_non_increasing(result.objective_history());
    assert_eq!(result.restart_objectives().len(), 10);
    let best = result
        .restart_objectives()
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    assert_eq!(result.objective(), best);
    // Centres, mapped back to feature units, lie near the true ones, sorted by the first coordinate.
    let centres = result.centres_in_feature_units();
    let expected = [[-3.0, 7.0, 2.0], [0.0, 0.0, 5.0], [6.0, 1.0, 0.0]];
    for (i, row) in expected.iter().enumerate() {
        for (k, v) in row.iter().enumerate() {
            assert!(
                (centres[(i, k)] - v).abs() < 0.35,
                "centre {i} feature {k}: {}",
                centres[(i, k)]
            );
        }
    }
}

#[test]
fn gk_finds_three_separated_blobs_and_has_unit_volume_norms() {
    let (x, truth) = three_blobs();
    let result = cluster(&x, &ClusterConfig::gk(3, 1)).unwrap();
    assert!(result.converged());
    assert!(adjusted_rand_index(result.labels(), &truth).unwrap() > 0.95);
    assert_rows_sum_to_one(result.memberships());
    let norms = result.norm_matrices().unwrap();
    assert_eq!(norms.len(), 3);
    for a in norms {
        assert!(
            (a.determinant() - 1.0).abs() < 1e-10,
            "det A = {}",
            a.determinant()
        );
    }
}

#[test]
fn gk_volume_follows_rho_and_its_objective_never_rises_without_regularisation() {
    let (x, _) = three_blobs();
    let mut config = ClusterConfig::gk(3, 3);
    config.algorithm = Algorithm::Gk(GkParams {
        gamma: 0.0,
        beta: 1e15,
        rho: 2.0,
    });
    config.n_restarts = 2;
    let result = cluster(&x, &config).unwrap();
    for a in result.norm_matrices().unwrap() {
        assert!((a.determinant() - 2.0).abs() < 2e-10);
    }
    assert_non_increasing(result.objective_history());
}

#[test]
fn gk_beats_fcm_on_elongated_blobs() {
    // Three long parallel bands: FCM's round clusters cut across them, GK's adapt to them.
    let centres = [vec![0.0, -2.0], vec![0.0, 0.0], vec![0.0, 2.0]];
    let (x, truth) = blobs(&centres, &[6.0, 0.25], 300, 11);
    let mut fcm_config = ClusterConfig::fcm(3, 5);
    fcm_config.sort_feature_idx = 1;
    let mut gk_config = ClusterConfig::gk(3, 5);
    gk_config.sort_feature_idx = 1;
    let fcm = cluster(&x, &fcm_config).unwrap();
    let gk = cluster(&x, &gk_config).unwrap();
    let ari_fcm = adjusted_rand_index(fcm.labels(), &truth).unwrap();
    let ari_gk = adjusted_rand_index(gk.labels(), &truth).unwrap();
    assert!(ari_gk > 0.95, "GK ARI {ari_gk}");
    assert!(
        ari_gk > ari_fcm + 0.3,
        "GK ARI {ari_gk} against FCM ARI {ari_fcm}"
    );
    // Sorted on the second feature, the labels are the bands in order.
    assert_eq!(&gk.labels()[..3], &[0, 1, 2]);
}

#[test]
fn same_seed_gives_the_same_bits() {
    let (x, _) = three_blobs();
    for config in [ClusterConfig::fcm(3, 42), ClusterConfig::gk(3, 42)] {
        let a = cluster(&x, &config).unwrap();
        let b = cluster(&x, &config).unwrap();
        assert_eq!(a, b);
        let bits = |m: &DMatrix<f64>| m.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(a.memberships()), bits(b.memberships()));
        assert_eq!(bits(a.centres()), bits(b.centres()));
    }
    // Another seed starts elsewhere: the restart objectives differ in their last bits at least.
    let a = cluster(&x, &ClusterConfig::fcm(3, 42)).unwrap();
    let c = cluster(&x, &ClusterConfig::fcm(3, 43)).unwrap();
    assert_ne!(a.restart_objectives(), c.restart_objectives());
}

#[test]
fn relabelling_follows_the_chosen_feature() {
    let (x, _) = three_blobs();
    let mut config = ClusterConfig::fcm(3, 9);
    for feature_idx in 0..3 {
        config.sort_feature_idx = feature_idx;
        let result = cluster(&x, &config).unwrap();
        let column = result.centres().column(feature_idx);
        assert!(column[0] < column[1] && column[1] < column[2]);
    }
}

#[test]
fn predicted_memberships_reproduce_the_fit_and_classify_new_points() {
    let (x, _) = three_blobs();
    for config in [ClusterConfig::fcm(3, 2), ClusterConfig::gk(3, 2)] {
        let result = cluster(&x, &config).unwrap();
        let predicted = result.predict_memberships(&x).unwrap();
        assert!((&predicted - result.memberships()).amax() < 1e-12);
        // New points at the true centres get the labels of those centres.
        let new = DMatrix::from_row_slice(3, 3, &[6.0, 1.0, 0.0, -3.0, 7.0, 2.0, 0.0, 0.0, 5.0]);
        assert_eq!(result.predict_labels(&new).unwrap(), vec![2, 0, 1]);
        assert_eq!(
            result.predict_memberships(&DMatrix::zeros(2, 2)),
            Err(ClusterError::FeatureCount {
                expected: 3,
                found: 2
            })
        );
    }
}

#[test]
fn a_clustering_rebuilt_from_its_parts_predicts_the_same_memberships() {
    let (x, _) = three_blobs();
    for config in [ClusterConfig::fcm(3, 2), ClusterConfig::gk(3, 2)] {
        let result = cluster(&x, &config).unwrap();
        let s = result.standardisation();
        let standardisation =
            fdd::cluster::Standardisation::new(s.mean().to_vec(), s.std().to_vec()).unwrap();
        let rebuilt = fdd::Clustering::from_parts(
            result.fuzzifier(),
            standardisation,
            result.centres().clone(),
            result.norm_matrices().map(<[DMatrix<f64>]>::to_vec),
        )
        .unwrap();
        assert_eq!(
            rebuilt.algorithm() == Algorithm::Fcm,
            config.algorithm == Algorithm::Fcm
        );
        assert_eq!(
            rebuilt.predict_memberships(&x).unwrap(),
            result.predict_memberships(&x).unwrap()
        );
        assert_eq!(rebuilt.predict_labels(&x).unwrap(), result.labels());
        assert_eq!(rebuilt.memberships().shape(), (0, 3));
    }
    let (x, _) = three_blobs();
    let result = cluster(&x, &ClusterConfig::fcm(3, 2)).unwrap();
    let s = result.standardisation().clone();
    let bad = |fuzzifier, centres: DMatrix<f64>, norm| {
        fdd::Clustering::from_parts(fuzzifier, s.clone(), centres, norm)
    };
    assert!(matches!(
        bad(1.0, result.centres().clone(), None),
        Err(ClusterError::Parameter { .. })
    ));
    assert!(matches!(
        bad(2.0, DMatrix::zeros(3, 2), None),
        Err(ClusterError::FeatureCount {
            expected: 3,
            found: 2
        })
    ));
    let mut nan = result.centres().clone();
    nan[(1, 2)] = f64::NAN;
    assert_eq!(
        bad(2.0, nan, None),
        Err(ClusterError::NonFinite {
            feature_idx: 2,
            sample_idx: 1
        })
    );
    let not_pd = vec![
        DMatrix::identity(3, 3),
        -DMatrix::identity(3, 3),
        DMatrix::identity(3, 3),
    ];
    assert_eq!(
        bad(2.0, result.centres().clone(), Some(not_pd)),
        Err(ClusterError::Degenerate {
            cluster_idx: 1,
            iteration: 0
        })
    );
}

#[test]
fn hard_weights_of_a_clustering_cover_the_confident_samples() {
    let (x, _) = three_blobs();
    let result = cluster(&x, &ClusterConfig::fcm(3, 1)).unwrap();
    // Interleaved labels form runs of one sample: every run is shorter than L_min.
    let w = RegionWeights::hard(result.memberships(), &HardWeightRule::standard(2)).unwrap();
    assert_eq!(w.matrix().sum(), 0.0);
    let rule = HardWeightRule {
        min_membership: 0.5,
        min_run: 1,
        transient: 0,
    };
    let w = RegionWeights::hard(result.memberships(), &rule)
        .unwrap()
        .matrix()
        .clone();
    let confident = result.memberships().iter().filter(|mu| **mu >= 0.5).count();
    assert_eq!(w.sum() as usize, confident);
}

#[test]
fn bad_input_gives_typed_errors() {
    let (mut x, _) = three_blobs();
    let n = x.nrows();
    assert_eq!(
        cluster(&x, &ClusterConfig::fcm(0, 1)),
        Err(ClusterError::ClusterCount {
            n_clusters: 0,
            n_samples: n
        })
    );
    let small = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    assert_eq!(
        cluster(&small, &ClusterConfig::fcm(3, 1)),
        Err(ClusterError::ClusterCount {
            n_clusters: 3,
            n_samples: 2
        })
    );
    let mut constant = x.clone();
    constant.column_mut(1).fill(3.5);
    assert!(matches!(
        cluster(&constant, &ClusterConfig::fcm(3, 1)),
        Err(ClusterError::ConstantFeature { feature_idx: 1, .. })
    ));
    let mut config = ClusterConfig::gk(3, 1);
    config.fuzzifier = 1.0;
    assert!(matches!(
        cluster(&x, &config),
        Err(ClusterError::Parameter {
            name: "fuzzifier",
            ..
        })
    ));
    config = ClusterConfig::gk(3, 1);
    config.algorithm = Algorithm::Gk(GkParams {
        gamma: 1.5,
        ..GkParams::standard()
    });
    assert!(matches!(
        cluster(&x, &config),
        Err(ClusterError::Parameter { name: "gamma", .. })
    ));
    x[(17, 2)] = f64::NAN;
    assert_eq!(
        cluster(&x, &ClusterConfig::fcm(3, 1)),
        Err(ClusterError::NonFinite {
            feature_idx: 2,
            sample_idx: 17
        })
    );
    assert_eq!(
        cluster(&DMatrix::zeros(0, 3), &ClusterConfig::fcm(1, 1)),
        Err(ClusterError::Empty {
            n_samples: 0,
            n_features: 3
        })
    );
}

#[test]
fn non_convergence_is_a_flag_not_an_error() {
    let (x, truth) = three_blobs();
    let mut config = ClusterConfig::fcm(3, 1);
    config.max_iterations = 2;
    config.n_restarts = 1;
    let result = cluster(&x, &config).unwrap();
    assert!(!result.converged());
    assert_eq!(result.n_iterations(), 2);
    assert_rows_sum_to_one(result.memberships());
    // A single cluster is trivially converged with all memberships 1.
    let one = cluster(&x.clone(), &ClusterConfig::fcm(1, 1)).unwrap();
    assert!(one.converged());
    assert!(one.memberships().iter().all(|mu| *mu == 1.0));
    assert!(adjusted_rand_index(one.labels(), &truth).unwrap().abs() < 1e-12);
}

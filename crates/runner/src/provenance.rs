//! What a reader needs to reproduce a number: the `provenance` object of `summary.json`.
//!
//! The build-time fields come from `build.rs` (the `GTFDD_*` compile-time variables); the CPU
//! features are detected when the run starts, because `matrixmultiply` (nalgebra's matrix product
//! for dynamically sized matrices) picks its kernel at run time, and its fused multiply-add
//! kernels round differently from the others. Two runs give byte-identical tables and JSON when
//! every field here agrees (the git commit clean, the same `Cargo.lock` with it) on the same
//! operating system and C library (the `f64` transcendental functions come from the platform's
//! `libm`); the thread count does not matter.

use serde::Serialize;

/// The build and the machine that produced a result.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Provenance {
    /// The version of the `runner` crate (the workspace version).
    pub gtfdd_version: String,
    /// `git rev-parse HEAD` at build time; `None` outside a git checkout of the workspace.
    pub git_commit: Option<String>,
    /// Whether the sources compiled into the binary differed from `git_commit` at build time
    /// (untracked files included); `None` outside a git checkout.
    pub git_dirty: Option<bool>,
    /// `rustc -V` of the compiler that built the binary.
    pub rustc_version: String,
    /// The target triple, e.g. `x86_64-unknown-linux-gnu`.
    pub target_triple: String,
    /// The cargo profile the binary was built with (`release` or `debug`, as cargo names them).
    pub profile: String,
    /// The optimisation level of the profile (`0` to `3`, `s`, `z`).
    pub opt_level: String,
    /// The compile-time target features that can change floating-point results (vector units and
    /// fused multiply-add), sorted; see [`FP_FEATURES`].
    pub target_features: Vec<String>,
    /// The same features as detected on the CPU of the run (x86 and x86-64 only; empty elsewhere).
    pub runtime_cpu_features: Vec<String>,
}

/// The target features recorded in [`Provenance`]: those that change which instructions compute
/// floating-point values (vector widths, fused multiply-add). The others (`fxsr`, `aes`, ...) do
/// not change a result.
pub const FP_FEATURES: &[&str] = &[
    "sse", "sse2", "sse3", "ssse3", "sse4.1", "sse4.2", "avx", "avx2", "fma", "avx512f", "neon",
    "fp16", "sve", "sve2", "simd128",
];

impl Provenance {
    /// The provenance of the running binary on the running machine.
    pub fn current() -> Self {
        Self {
            gtfdd_version: env!("CARGO_PKG_VERSION").to_owned(),
            git_commit: option_env!("GTFDD_GIT_COMMIT").map(str::to_owned),
            git_dirty: option_env!("GTFDD_GIT_DIRTY").map(|dirty| dirty == "true"),
            rustc_version: env!("GTFDD_RUSTC_VERSION").to_owned(),
            target_triple: env!("GTFDD_TARGET").to_owned(),
            profile: env!("GTFDD_PROFILE").to_owned(),
            opt_level: env!("GTFDD_OPT_LEVEL").to_owned(),
            target_features: fp_features(env!("GTFDD_TARGET_FEATURES").split(',')),
            runtime_cpu_features: runtime_cpu_features(),
        }
    }
}

/// The members of `features` that are in [`FP_FEATURES`], sorted and without repeats.
fn fp_features<'a>(features: impl Iterator<Item = &'a str>) -> Vec<String> {
    let mut kept: Vec<String> = features
        .map(str::trim)
        .filter(|feature| FP_FEATURES.contains(feature))
        .map(str::to_owned)
        .collect();
    kept.sort();
    kept.dedup();
    kept
}

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
fn runtime_cpu_features() -> Vec<String> {
    let detected = [
        ("sse", std::arch::is_x86_feature_detected!("sse")),
        ("sse2", std::arch::is_x86_feature_detected!("sse2")),
        ("sse3", std::arch::is_x86_feature_detected!("sse3")),
        ("ssse3", std::arch::is_x86_feature_detected!("ssse3")),
        ("sse4.1", std::arch::is_x86_feature_detected!("sse4.1")),
        ("sse4.2", std::arch::is_x86_feature_detected!("sse4.2")),
        ("avx", std::arch::is_x86_feature_detected!("avx")),
        ("avx2", std::arch::is_x86_feature_detected!("avx2")),
        ("fma", std::arch::is_x86_feature_detected!("fma")),
        ("avx512f", std::arch::is_x86_feature_detected!("avx512f")),
    ];
    fp_features(
        detected
            .iter()
            .filter(|(_, on)| *on)
            .map(|(feature, _)| *feature),
    )
}

#[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
fn runtime_cpu_features() -> Vec<String> {
    Vec::new()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_only_floating_point_features_sorted_once() {
        let kept = fp_features("fxsr,sse2,sse,aes,fma,sse2,".split(','));
        assert_eq!(kept, ["fma", "sse", "sse2"]);
    }

    #[test]
    fn current_describes_this_build() {
        let provenance = Provenance::current();
        assert_eq!(provenance.gtfdd_version, env!("CARGO_PKG_VERSION"));
        assert!(provenance.rustc_version.starts_with("rustc "));
        assert!(!provenance.target_triple.is_empty());
        if let Some(commit) = &provenance.git_commit {
            assert_eq!(commit.len(), 40, "{commit}");
            assert!(commit.chars().all(|c| c.is_ascii_hexdigit()));
            assert!(provenance.git_dirty.is_some());
        }
        // What the compiler may assume, the CPU that runs the test must have.
        for feature in &provenance.target_features {
            if cfg!(any(target_arch = "x86", target_arch = "x86_64")) {
                assert!(
                    provenance.runtime_cpu_features.contains(feature),
                    "{feature} enabled at compile time but not detected"
                );
            }
        }
    }
}

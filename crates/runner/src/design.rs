//! The residual-generator designs the protocol compares (method.md decision 4) and [`PerDesign`],
//! a value for each of them, so that no table is indexed by `design as usize`.

use std::ops::{Index, IndexMut};

use serde::{Deserialize, Serialize};

/// The three designs whose residuals the tables compare (method.md decision 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Design {
    /// Luenberger observer, no decoupling.
    Classical,
    /// `K = E*`: the paper's robust design (its tables' "dead-beat observer").
    Decoupled,
    /// `A - KC` nilpotent: the literal dead-beat (finite-memory parity) design.
    DeadBeat,
}

impl Design {
    /// All designs, in table order.
    pub const ALL: [Design; 3] = [Design::Classical, Design::Decoupled, Design::DeadBeat];

    /// Name in files (`classical`, `decoupled`, `dead_beat`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Design::Classical => "classical",
            Design::Decoupled => "decoupled",
            Design::DeadBeat => "dead_beat",
        }
    }

    /// The designs the paper calls robust, compared against the classical one in the ratios.
    pub const ROBUST: [Design; 2] = [Design::Decoupled, Design::DeadBeat];
}

/// One value per design, serialised as `{"classical": .., "decoupled": .., "dead_beat": ..}`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PerDesign<T> {
    /// The classical observer's value.
    pub classical: T,
    /// The decoupled observer's value.
    pub decoupled: T,
    /// The dead-beat observer's value.
    pub dead_beat: T,
}

impl<T> PerDesign<T> {
    /// The value of `f` for every design.
    pub fn from_fn(mut f: impl FnMut(Design) -> T) -> Self {
        Self {
            classical: f(Design::Classical),
            decoupled: f(Design::Decoupled),
            dead_beat: f(Design::DeadBeat),
        }
    }

    /// The value of a fallible `f` for every design, or the first error (in [`Design::ALL`] order).
    pub fn try_from_fn<E>(mut f: impl FnMut(Design) -> Result<T, E>) -> Result<Self, E> {
        Ok(Self {
            classical: f(Design::Classical)?,
            decoupled: f(Design::Decoupled)?,
            dead_beat: f(Design::DeadBeat)?,
        })
    }

    /// `(design, value)` pairs in [`Design::ALL`] order.
    pub fn iter(&self) -> impl Iterator<Item = (Design, &T)> {
        Design::ALL.into_iter().map(move |d| (d, &self[d]))
    }

    /// A new value per design from this one.
    pub fn map<'a, U>(&'a self, mut f: impl FnMut(Design, &'a T) -> U) -> PerDesign<U> {
        PerDesign::from_fn(|d| f(d, &self[d]))
    }
}

impl<T> Index<Design> for PerDesign<T> {
    type Output = T;

    fn index(&self, design: Design) -> &T {
        match design {
            Design::Classical => &self.classical,
            Design::Decoupled => &self.decoupled,
            Design::DeadBeat => &self.dead_beat,
        }
    }
}

impl<T> IndexMut<Design> for PerDesign<T> {
    fn index_mut(&mut self, design: Design) -> &mut T {
        match design {
            Design::Classical => &mut self.classical,
            Design::Decoupled => &mut self.decoupled,
            Design::DeadBeat => &mut self.dead_beat,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_design_indexes_and_serialises_by_name() {
        let values = PerDesign::from_fn(|d| d.name().len());
        assert_eq!(values[Design::DeadBeat], "dead_beat".len());
        let names: Vec<Design> = values.iter().map(|(d, _)| d).collect();
        assert_eq!(names, Design::ALL);
        let json = serde_json::to_string(&values).unwrap_or_default();
        assert_eq!(json, r#"{"classical":9,"decoupled":9,"dead_beat":9}"#);
        let doubled = values.map(|_, v| 2 * v);
        assert_eq!(doubled.classical, 18);
        let failed: Result<PerDesign<u8>, &str> = PerDesign::try_from_fn(|d| match d {
            Design::Decoupled => Err("decoupled"),
            _ => Ok(0),
        });
        assert_eq!(failed, Err("decoupled"));
    }
}

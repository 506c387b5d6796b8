//! Diagonal gains given as one value for every joint or one value per joint.

use alloc::vec::Vec;

use robodyn::Vector;

use crate::error::{ControlError, Result};

/// A diagonal gain matrix `diag(g_1 … g_N)`: `Uniform(g)` is `g I`; `PerJoint` lists the
/// diagonal. In a scenario file it is a number (`k1 = 1800.0`) or an array
/// (`k1 = [1800.0, 1800.0, 900.0]`).
#[derive(Debug, Clone, PartialEq)]
pub enum Gain {
    /// The same value on every joint.
    Uniform(f64),
    /// One value per joint.
    PerJoint(Vec<f64>),
}

impl Gain {
    /// The diagonal for an `N`-joint arm.
    ///
    /// # Errors
    /// [`ControlError::DimensionMismatch`] if a per-joint gain does not have `N` entries.
    pub fn resolve<const N: usize>(&self, name: &'static str) -> Result<Vector<N>> {
        match self {
            Gain::Uniform(g) => Ok(Vector::repeat(*g)),
            Gain::PerJoint(v) if v.len() == N => Ok(Vector::from_column_slice(v)),
            Gain::PerJoint(v) => Err(ControlError::DimensionMismatch { name, expected: N, got: v.len() }),
        }
    }
}

impl From<f64> for Gain {
    fn from(g: f64) -> Self {
        Gain::Uniform(g)
    }
}

#[cfg(feature = "serde")]
mod serde_impl {
    use super::Gain;
    use serde::de::{self, SeqAccess, Visitor};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    impl Serialize for Gain {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            match self {
                Gain::Uniform(g) => s.serialize_f64(*g),
                Gain::PerJoint(v) => v.serialize(s),
            }
        }
    }

    struct GainVisitor;

    impl<'de> Visitor<'de> for GainVisitor {
        type Value = Gain;

        fn expecting(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
            f.write_str("a number (the same gain on every joint) or an array of numbers (one per joint)")
        }

        fn visit_f64<E: de::Error>(self, v: f64) -> Result<Gain, E> {
            Ok(Gain::Uniform(v))
        }

        fn visit_i64<E: de::Error>(self, v: i64) -> Result<Gain, E> {
            Ok(Gain::Uniform(v as f64))
        }

        fn visit_u64<E: de::Error>(self, v: u64) -> Result<Gain, E> {
            Ok(Gain::Uniform(v as f64))
        }

        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Gain, A::Error> {
            let mut v = Vec::new();
            while let Some(x) = seq.next_element::<f64>()? {
                v.push(x);
            }
            Ok(Gain::PerJoint(v))
        }
    }

    impl<'de> Deserialize<'de> for Gain {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Gain, D::Error> {
            d.deserialize_any(GainVisitor)
        }
    }
}

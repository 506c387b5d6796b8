//! Building an operator from plain data.

use crate::error::Result;
use crate::gl::GrunwaldLetnikov;
use crate::operator::{Operation, StreamingOperator};

/// The discretisation rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Method {
    /// Grünwald–Letnikov (first order).
    #[default]
    GrunwaldLetnikov,
}

/// How the past of the signal is stored and summed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Backend {
    /// Every sample kept, exact direct sum: `O(n)` per step.
    #[default]
    Full,
}

/// Everything needed to build a streaming operator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatorSpec {
    /// Derivative or integral, with its order.
    pub operation: Operation,
    /// Sampling period (s).
    pub h: f64,
    /// Number of channels of the signal.
    pub channels: usize,
    /// Number of samples the stream must accept (`floor(T/h) + 1` for a horizon `T`).
    pub capacity: usize,
    /// Discretisation rule.
    pub method: Method,
    /// History backend.
    pub backend: Backend,
}

impl OperatorSpec {
    /// A spec with the default method and backend.
    pub fn new(operation: Operation, h: f64, channels: usize, capacity: usize) -> Self {
        Self {
            operation,
            h,
            channels,
            capacity,
            method: Method::default(),
            backend: Backend::default(),
        }
    }

    /// Builds the operator.
    ///
    /// # Errors
    /// Whatever the chosen method's constructor rejects (see [`GrunwaldLetnikov::new`]).
    pub fn build(&self) -> Result<Box<dyn StreamingOperator + Send>> {
        match (self.method, self.backend) {
            (Method::GrunwaldLetnikov, Backend::Full) => Ok(Box::new(GrunwaldLetnikov::new(
                self.operation,
                self.h,
                self.channels,
                self.capacity,
            )?)),
        }
    }
}

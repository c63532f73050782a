//! Regression tests (issue 11): estop.

#[allow(unused_imports)]
use crate::support;

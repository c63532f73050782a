//! Regression tests (issue 11): http_surface.

#[allow(unused_imports)]
use crate::support;

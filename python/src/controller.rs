//! `tandem.Controller`: tandem-core's [`Controller`] (DESIGN §3, the very
//! struct `tandem replay` and the server's control thread step), for a
//! simulator written in Python to close the loop around.
//!
//! Each `step(u_h, f, dt)` is one tick, DESIGN §3 steps 1–6 in order: u_h
//! the person's wrench `[f_x, f_y, τ_z]` in the body frame (N, N, N·m),
//! `f` the four chamber forces f_1…f_4 (N, compression positive), `dt` the
//! time it integrates over (s; 0.002 in the loop). It returns every signal
//! of the tick ([`TickOutput`]) as a dict. A tick with a non-finite input
//! or a dt that is not finite and > 0 is refused as the loop refuses it:
//! the robot is stopped (`v` = 0) and `input_rejected` is true.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use tandem_core::admittance::{Controller as CoreController, ControllerInput, TickOutput};
use tandem_core::params::{Params, ParamsPatch};

use crate::errors::Invalid;
use crate::pyde::{from_py, not_a_dict};
use crate::to_py::json_to_py;

/// `params` (a dict of DESIGN §6 names, or None) laid over `base` and
/// validated, refused as `PATCH /api/params` refuses it.
fn patched(py: Python<'_>, base: &Params, params: Option<&Bound<'_, PyAny>>) -> PyResult<Params> {
    let Some(params) = params.filter(|p| !p.is_none()) else {
        return Ok(*base);
    };
    if !params.is_instance_of::<PyDict>() {
        return Err(not_a_dict("params", params));
    }
    let patch: ParamsPatch = from_py(params).map_err(|e| Invalid::from_serde(&e).into_err(py))?;
    let next = base.patched(&patch);
    next.validate().map_err(|e| Invalid::from(e).into_err(py))?;
    Ok(next)
}

fn tuple<'py, const N: usize>(py: Python<'py>, x: [f64; N]) -> PyResult<Bound<'py, PyTuple>> {
    PyTuple::new(py, x)
}

/// The tick's signals, keyed as [`TickOutput`] serialises them. The
/// struct is taken apart whole, so a signal added to it fails to compile
/// here until it is passed on.
fn tick_dict<'py>(py: Python<'py>, t: &TickOutput) -> PyResult<Bound<'py, PyDict>> {
    let TickOutput {
        v,
        u_h,
        u,
        power_w,
        zeta,
        f,
        f_m,
        w,
        dw_dfm,
        f_v,
        energy_j,
        pose,
        barrier_violated,
        f_hat,
        f_hat_m,
        input_rejected,
        dt_s,
    } = *t;
    let d = PyDict::new(py);
    d.set_item("v", tuple(py, v)?)?;
    d.set_item("u_h", tuple(py, u_h)?)?;
    d.set_item("u", tuple(py, u)?)?;
    d.set_item("power_w", power_w)?;
    d.set_item("zeta", zeta)?;
    d.set_item("f", tuple(py, f)?)?;
    d.set_item("f_m", f_m)?;
    d.set_item("w", w)?;
    d.set_item("dw_dfm", dw_dfm)?;
    d.set_item("f_v", f_v)?;
    d.set_item("energy_j", energy_j)?;
    d.set_item("pose", tuple(py, pose)?)?;
    d.set_item("barrier_violated", barrier_violated)?;
    d.set_item("f_hat", tuple(py, f_hat)?)?;
    d.set_item("f_hat_m", f_hat_m)?;
    d.set_item("input_rejected", input_rejected)?;
    d.set_item("dt_s", dt_s)?;
    Ok(d)
}

/// The admittance + barrier controller of DESIGN §3, at rest.
///
/// `Controller(params=None)`: `params` is a dict of DESIGN §6 names laid
/// over the paper's defaults (as `PATCH /api/params` lays a body), refused
/// with `ValidationError` naming the field and the rule.
#[pyclass(name = "Controller", module = "tandem")]
#[derive(Debug)]
pub struct Controller {
    inner: CoreController,
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (params = None))]
    fn new(py: Python<'_>, params: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let params = patched(py, &Params::default(), params)?;
        let inner = CoreController::new(params).map_err(|e| Invalid::from(e).into_err(py))?;
        Ok(Self { inner })
    }

    /// One tick: `u_h` = [f_x, f_y, τ_z] (N, N, N·m, body frame), `f` =
    /// [f_1, f_2, f_3, f_4] (N, compression positive), `dt` (s). Returns
    /// the tick's signals: `v` (the command v_{k+1}), `u_h`, `u`,
    /// `power_w`, `zeta`, `f`, `f_m`, `w`, `dw_dfm`, `f_v`, `energy_j`,
    /// `pose`, `barrier_violated`, `input_rejected`, `dt_s`.
    #[pyo3(signature = (u_h, f, dt = 0.002))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        u_h: [f64; 3],
        f: [f64; 4],
        dt: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let tick = self.inner.step(&ControllerInput { u_h, f, dt_s: dt });
        tick_dict(py, &tick)
    }

    /// Lays `params` (a dict of DESIGN §6 names) over the parameters in
    /// force, all or nothing, keeping the state (v, E, pose): what the
    /// server does at a tick boundary on `PATCH /api/params`.
    fn set_params(&mut self, py: Python<'_>, params: &Bound<'_, PyAny>) -> PyResult<()> {
        let next = patched(py, self.inner.params(), Some(params))?;
        self.inner
            .set_params(next)
            .map_err(|e| Invalid::from(e).into_err(py))
    }

    /// Back to rest: v = 0, E = 0, pose = 0 (the parameters stay).
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// The parameters in force, every DESIGN §6 name.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, self.inner.params())
    }

    /// The state: `v` (m/s, m/s, rad/s), `energy_j` (J), `pose` (m, m, rad).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, self.inner.state())
    }

    fn __repr__(&self) -> String {
        let s = self.inner.state();
        format!(
            "Controller(v={:?}, energy_j={}, pose={:?})",
            s.v, s.energy_j, s.pose
        )
    }
}

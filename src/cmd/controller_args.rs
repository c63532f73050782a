//! Flags shared by every command that runs the controller: a parameter file
//! and the two switches the paper's experiments flip.

use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, ValueEnum};
use tandem_core::params::{DampingMode, Params};

/// `--bap on|off`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OnOff {
    /// Barrier torque applied.
    On,
    /// Barrier torque not applied (still computed and logged).
    Off,
}

/// `--damping variable|low|high`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DampingArg {
    /// Power-based variable ζ.
    Variable,
    /// ζ = zeta_low.
    Low,
    /// ζ = zeta_high.
    High,
}

impl From<DampingArg> for DampingMode {
    fn from(d: DampingArg) -> Self {
        match d {
            DampingArg::Variable => Self::Variable,
            DampingArg::Low => Self::Low,
            DampingArg::High => Self::High,
        }
    }
}

/// Parameter file plus overrides; flags win over the file.
#[derive(Debug, Clone, Args)]
pub struct ControllerArgs {
    /// JSON object with any subset of the DESIGN §6 parameter names, laid
    /// over the paper's defaults.
    #[arg(long, value_name = "P.json")]
    pub params: Option<PathBuf>,
    /// Barrier artificial potential on or off (overrides the file).
    #[arg(long, value_enum)]
    pub bap: Option<OnOff>,
    /// Damping mode (overrides the file).
    #[arg(long, value_enum)]
    pub damping: Option<DampingArg>,
}

impl ControllerArgs {
    /// The validated parameters these flags describe.
    ///
    /// # Errors
    /// An unreadable or invalid parameter file, naming the file and field.
    pub fn params(&self) -> anyhow::Result<Params> {
        let mut params = Params::default();
        if let Some(path) = &self.params {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading parameter file {}", path.display()))?;
            params = params
                .patched_from_json(&text)
                .with_context(|| format!("parameter file {}", path.display()))?;
        }
        if let Some(bap) = self.bap {
            params.bap = bap == OnOff::On;
        }
        if let Some(d) = self.damping {
            params.damping_mode = d.into();
        }
        Ok(params)
    }
}

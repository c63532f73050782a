//! Commands to the stand-in cup: typed on stdin (`pull 10`), mapped from
//! keys, or scheduled by a JSON script of timed events.

use std::path::Path;

use serde::Deserialize;
use thiserror::Error;

/// One change to what the person does to the cup, or to the stream.
#[derive(Debug, Clone, PartialEq)]
pub enum CupCommand {
    /// Set the pull, N.
    Pull(f64),
    /// Add to the pull, N.
    AddPull(f64),
    /// Set the yaw moment, N·m.
    Turn(f64),
    /// Add to the yaw moment, N·m.
    AddTurn(f64),
    /// Set explicit chamber forces f_1..f_4, N.
    Forces([f64; 4]),
    /// Let go: no pull, no turn, no explicit forces.
    Release,
    /// Stop (true) or resume (false) the line stream, keeping the port open.
    Stall(bool),
    /// Flip the stall.
    ToggleStall,
    /// Lose (true) or regain (false) the vacuum.
    VacuumLost(bool),
    /// Flip the vacuum.
    ToggleVacuum,
    /// Write this text and a CRLF as it is (for malformed-line tests).
    Raw(String),
    /// End the stand-in.
    Quit,
}

/// Why a command line was not understood.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("cup command `{line}`: {rule}")]
pub struct CommandError {
    /// The line as given.
    pub line: String,
    /// What was expected.
    pub rule: &'static str,
}

const USAGE: &str = "expected one of: pull N | turn NM | forces F1 F2 F3 F4 | release | \
                     stall | resume | vacuum lost|ok | raw TEXT | quit";

/// Parses one stdin command line. Blank lines and `#` comments are `None`.
///
/// # Errors
/// [`CommandError`] with the expected forms.
pub fn parse_command(line: &str) -> Result<Option<CupCommand>, CommandError> {
    let trimmed = line.trim();
    if trimmed.is_empty() || trimmed.starts_with('#') {
        return Ok(None);
    }
    let err = |rule| CommandError {
        line: trimmed.to_owned(),
        rule,
    };
    let (word, rest) = trimmed.split_once(' ').unwrap_or((trimmed, ""));
    let number = |s: &str| -> Result<f64, CommandError> {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| err("needs one finite number"))
    };
    let cmd = match word {
        "pull" => CupCommand::Pull(number(rest)?),
        "turn" => CupCommand::Turn(number(rest)?),
        "forces" => {
            let values: Vec<f64> = rest
                .split_whitespace()
                .map(number)
                .collect::<Result<_, _>>()?;
            let forces: [f64; 4] = values
                .try_into()
                .map_err(|_| err("needs four numbers f1 f2 f3 f4 (N)"))?;
            CupCommand::Forces(forces)
        }
        "release" => CupCommand::Release,
        "stall" => CupCommand::Stall(true),
        "resume" => CupCommand::Stall(false),
        "vacuum" => match rest.trim() {
            "lost" => CupCommand::VacuumLost(true),
            "ok" | "held" => CupCommand::VacuumLost(false),
            _ => return Err(err("vacuum takes `lost` or `ok`")),
        },
        "raw" => CupCommand::Raw(rest.to_owned()),
        "quit" | "exit" => CupCommand::Quit,
        _ => return Err(err(USAGE)),
    };
    Ok(Some(cmd))
}

/// A timed event of a script: every field but `at_s` optional.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CupEvent {
    /// When, s after the stream starts.
    pub at_s: f64,
    /// Set the pull, N.
    pub pull_n: Option<f64>,
    /// Set the yaw moment, N·m.
    pub turn_nm: Option<f64>,
    /// Set explicit chamber forces, N.
    pub chamber_forces_n: Option<[f64; 4]>,
    /// Let go first (then the fields above apply).
    #[serde(default)]
    pub release: bool,
    /// Lose or regain the vacuum.
    pub vacuum_lost: Option<bool>,
    /// Stall or resume the stream.
    pub stalled: Option<bool>,
    /// End the stand-in.
    #[serde(default)]
    pub quit: bool,
}

impl CupEvent {
    /// The commands this event stands for, in order.
    #[must_use]
    pub fn commands(&self) -> Vec<CupCommand> {
        let mut out = Vec::new();
        if self.release {
            out.push(CupCommand::Release);
        }
        out.extend(self.pull_n.map(CupCommand::Pull));
        out.extend(self.turn_nm.map(CupCommand::Turn));
        out.extend(self.chamber_forces_n.map(CupCommand::Forces));
        out.extend(self.vacuum_lost.map(CupCommand::VacuumLost));
        out.extend(self.stalled.map(CupCommand::Stall));
        if self.quit {
            out.push(CupCommand::Quit);
        }
        out
    }
}

/// A script: `{"events": [{"at_s": 0, "pull_n": 10}, …]}`, sorted by time.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CupScript {
    /// The events.
    pub events: Vec<CupEvent>,
}

/// Why a script file could not be used.
#[derive(Debug, Error)]
pub enum ScriptError {
    /// Unreadable.
    #[error("reading cup script {path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// Not a valid script.
    #[error("cup script {path}: {message}")]
    Invalid {
        /// The file.
        path: String,
        /// What is wrong, naming the field.
        message: String,
    },
}

impl CupScript {
    /// Loads and checks a script file; events come out sorted by `at_s`.
    ///
    /// # Errors
    /// Unreadable, not JSON, an unknown field, or a bad time.
    pub fn load(path: &Path) -> Result<Self, ScriptError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ScriptError::Read {
            path: name.clone(),
            source,
        })?;
        let invalid = |message: String| ScriptError::Invalid {
            path: name.clone(),
            message,
        };
        let mut script: Self = serde_json::from_str(&text).map_err(|e| invalid(e.to_string()))?;
        if let Some(k) = script
            .events
            .iter()
            .position(|e| !(e.at_s.is_finite() && e.at_s >= 0.0))
        {
            return Err(invalid(format!(
                "events[{k}].at_s must be finite and >= 0 s"
            )));
        }
        script.events.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
        Ok(script)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_parse() {
        assert_eq!(parse_command("pull 10"), Ok(Some(CupCommand::Pull(10.0))));
        assert_eq!(
            parse_command(" turn -0.5 "),
            Ok(Some(CupCommand::Turn(-0.5)))
        );
        assert_eq!(
            parse_command("forces -1 -2 3 4"),
            Ok(Some(CupCommand::Forces([-1.0, -2.0, 3.0, 4.0])))
        );
        assert_eq!(parse_command("stall"), Ok(Some(CupCommand::Stall(true))));
        assert_eq!(parse_command("resume"), Ok(Some(CupCommand::Stall(false))));
        assert_eq!(
            parse_command("vacuum lost"),
            Ok(Some(CupCommand::VacuumLost(true)))
        );
        assert_eq!(
            parse_command("raw 1,2,x"),
            Ok(Some(CupCommand::Raw("1,2,x".into())))
        );
        assert_eq!(parse_command("# note"), Ok(None));
        assert!(parse_command("pull many").is_err());
        assert!(parse_command("forces 1 2").is_err());
        assert!(parse_command("jump").is_err());
    }

    #[test]
    fn events_expand_in_order() {
        let e = CupEvent {
            at_s: 1.0,
            release: true,
            pull_n: Some(5.0),
            stalled: Some(true),
            ..CupEvent::default()
        };
        assert_eq!(
            e.commands(),
            [
                CupCommand::Release,
                CupCommand::Pull(5.0),
                CupCommand::Stall(true)
            ]
        );
    }
}

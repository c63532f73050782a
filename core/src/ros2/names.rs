//! ROS 2's names on DDS: a topic `/ns/name` is the DDS topic `rt/ns/name`
//! and a message type `pkg/msg/Name` the DDS type `pkg::msg::dds_::Name_`
//! (the mapping every DDS rmw uses), with the rules ROS 2 puts on names,
//! checked before a participant announces anything: a lab's `ros2 topic
//! list` would hide, or a ROS 2 node refuse, a name that breaks them.

use thiserror::Error;

/// The prefix rmw gives topics (services and actions have others).
pub const TOPIC_PREFIX: &str = "rt";

/// The longest DDS topic name Tandem announces (characters). ROS 2 keeps
/// room under DDS's 256-character names for its prefixes; this bound is
/// Tandem's own, on the safe side of both.
pub const MAX_DDS_TOPIC_CHARS: usize = 200;

/// A name that breaks a ROS 2 naming rule.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{name:?}: {rule}")]
pub struct NameError {
    /// The name as given.
    pub name: String,
    /// The rule it breaks.
    pub rule: &'static str,
}

fn refuse(name: &str, rule: &'static str) -> NameError {
    NameError {
        name: name.to_owned(),
        rule,
    }
}

/// The rules of one token (the text between slashes): not empty, only
/// ASCII letters, digits and underscores, no leading digit, no repeated
/// underscores. Substitutions (`~`, `{node}`) are refused: Tandem has no
/// node name to expand them with.
fn check_token(whole: &str, token: &str) -> Result<(), NameError> {
    if token.is_empty() {
        return Err(refuse(
            whole,
            "must not contain repeated slashes or end with a slash",
        ));
    }
    if !token.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Err(refuse(
            whole,
            "may contain only ASCII letters, digits, underscores and slashes",
        ));
    }
    if token.starts_with(|c: char| c.is_ascii_digit()) {
        return Err(refuse(whole, "a name token must not start with a digit"));
    }
    if token.contains("__") {
        return Err(refuse(whole, "must not contain repeated underscores"));
    }
    Ok(())
}

/// Checks a namespace: absolute (`/` or `/lab/tandem`), each token by
/// ROS 2's rules, no trailing slash.
///
/// # Errors
/// The rule it breaks.
pub fn check_namespace(namespace: &str) -> Result<(), NameError> {
    let Some(rest) = namespace.strip_prefix('/') else {
        return Err(refuse(namespace, "a namespace must start with '/'"));
    };
    if rest.is_empty() {
        return Ok(());
    }
    rest.split('/').try_for_each(|t| check_token(namespace, t))
}

/// Checks a topic name: relative (`wrench`, `cmd/vel`, resolved under the
/// namespace) or absolute (`/tf`, global).
///
/// # Errors
/// The rule it breaks.
pub fn check_topic(name: &str) -> Result<(), NameError> {
    let rest = name.strip_prefix('/').unwrap_or(name);
    if rest.is_empty() {
        return Err(refuse(name, "a topic name must not be empty"));
    }
    rest.split('/').try_for_each(|t| check_token(name, t))
}

/// The fully qualified ROS 2 name of `name` in `namespace`: an absolute
/// name stays as it is, a relative one goes under the namespace.
///
/// # Errors
/// Either breaks a rule.
pub fn resolve(namespace: &str, name: &str) -> Result<String, NameError> {
    check_namespace(namespace)?;
    check_topic(name)?;
    if name.starts_with('/') {
        return Ok(name.to_owned());
    }
    let ns = namespace.trim_end_matches('/');
    Ok(format!("{ns}/{name}"))
}

/// The DDS topic that carries ROS 2 topic `name` in `namespace`:
/// `("/tandem", "wrench")` → `rt/tandem/wrench`, `("/tandem", "/tf")` →
/// `rt/tf`.
///
/// # Errors
/// A name that breaks a rule, or one too long.
pub fn dds_topic(namespace: &str, name: &str) -> Result<String, NameError> {
    let full = resolve(namespace, name)?;
    let dds = format!("{TOPIC_PREFIX}{full}");
    if dds.chars().count() > MAX_DDS_TOPIC_CHARS {
        return Err(refuse(
            &full,
            "the topic's DDS name must be at most 200 characters",
        ));
    }
    Ok(dds)
}

/// The DDS type name of ROS 2 type `pkg/msg/Name`:
/// `pkg::msg::dds_::Name_`.
///
/// # Errors
/// Not of the form `pkg/msg/Name`.
pub fn dds_type(ros_type: &str) -> Result<String, NameError> {
    let parts: Vec<&str> = ros_type.split('/').collect();
    let [pkg, "msg", name] = parts.as_slice() else {
        return Err(refuse(ros_type, "a message type must be pkg/msg/Name"));
    };
    check_token(ros_type, pkg)?;
    check_token(ros_type, name)?;
    Ok(format!("{pkg}::msg::dds_::{name}_"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topics_map_under_the_namespace_and_global_names_stay_global() {
        assert_eq!(
            dds_topic("/tandem", "wrench").expect("ok"),
            "rt/tandem/wrench"
        );
        assert_eq!(
            dds_topic("/lab/dog_1", "cmd_vel").expect("ok"),
            "rt/lab/dog_1/cmd_vel"
        );
        assert_eq!(dds_topic("/tandem", "/tf").expect("ok"), "rt/tf");
        assert_eq!(dds_topic("/", "wrench").expect("ok"), "rt/wrench");
        assert_eq!(
            dds_topic("/tandem", "/diagnostics").expect("ok"),
            "rt/diagnostics"
        );
    }

    #[test]
    fn namespaces_break_rules_with_the_rule_named() {
        for (ns, rule) in [
            ("tandem", "start with '/'"),
            ("/tandem/", "end with a slash"),
            ("//tandem", "repeated slashes"),
            ("/tan dem", "only ASCII"),
            ("/tandem-1", "only ASCII"),
            ("/1tandem", "start with a digit"),
            ("/lab/2dog", "start with a digit"),
            ("/tan__dem", "repeated underscores"),
            ("/~/x", "only ASCII"),
            ("/{node}", "only ASCII"),
            ("", "start with '/'"),
        ] {
            let e = check_namespace(ns).expect_err(ns);
            assert!(e.rule.contains(rule), "{ns}: {e}");
            assert_eq!(e.name, ns);
        }
        for ns in ["/", "/tandem", "/lab/dog_2", "/_x", "/Tandem"] {
            assert!(check_namespace(ns).is_ok(), "{ns}");
        }
    }

    #[test]
    fn topic_names_follow_the_same_token_rules() {
        for bad in ["", "/", "wrench/", "a//b", "9lives", "a b", "a__b", "é"] {
            assert!(check_topic(bad).is_err(), "{bad:?}");
        }
        assert!(check_topic("cmd_vel").is_ok());
        assert!(check_topic("/tf").is_ok());
        let long = "x".repeat(MAX_DDS_TOPIC_CHARS);
        let e = dds_topic("/tandem", &long).expect_err("too long");
        assert!(e.rule.contains("200"), "{e}");
    }

    #[test]
    fn types_map_to_the_dds_names_rmw_uses() {
        assert_eq!(
            dds_type("geometry_msgs/msg/WrenchStamped").expect("ok"),
            "geometry_msgs::msg::dds_::WrenchStamped_"
        );
        assert_eq!(
            dds_type("tf2_msgs/msg/TFMessage").expect("ok"),
            "tf2_msgs::msg::dds_::TFMessage_"
        );
        for bad in [
            "geometry_msgs/WrenchStamped",
            "a/srv/B",
            "a/msg/",
            "/msg/B",
            "a/msg/B/c",
        ] {
            assert!(dds_type(bad).is_err(), "{bad}");
        }
    }
}

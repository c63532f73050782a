//! Why a request failed, with the server's own words when it gave some.

use tandem_core::protocol::error::ErrorBody;

/// A failed request: no answer, or a non-2xx answer.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ApiFailure {
    /// The HTTP status, if the server answered at all.
    pub status: Option<u16>,
    /// What to show: the server's message, or the transport error.
    pub message: String,
    /// The parameter the server names as the culprit, if any.
    pub field: Option<String>,
    /// The rule the server names, if any: for a 409 the why of a refusal
    /// (leaving shadow while the robot does not stand still).
    pub rule: Option<String>,
}

impl ApiFailure {
    /// The server could not be reached (or the answer could not be read).
    #[must_use]
    pub fn transport(message: impl Into<String>) -> Self {
        Self {
            status: None,
            message: message.into(),
            field: None,
            rule: None,
        }
    }

    /// A non-2xx answer. The server's error body
    /// (`tandem_core::protocol::error::ErrorBody`: `error`, and `field`
    /// where one is to blame) gives the message and the field; any other
    /// body (a proxy's page) is shown as it is, cut to a line.
    #[must_use]
    pub fn from_response(status: u16, body: &str) -> Self {
        if let Ok(e) = serde_json::from_str::<ErrorBody>(body) {
            return Self {
                status: Some(status),
                message: e.error,
                field: e.field,
                rule: e.rule,
            };
        }
        let line = body.lines().next().unwrap_or_default().trim();
        let message = if line.is_empty() {
            format!("HTTP {status}")
        } else {
            line.chars().take(200).collect()
        };
        Self {
            status: Some(status),
            message,
            field: None,
            rule: None,
        }
    }

    /// The message with the server's rule when it gave one the message
    /// does not already hold.
    #[must_use]
    pub fn with_rule(&self) -> String {
        match &self.rule {
            Some(rule) if !self.message.contains(rule.as_str()) => {
                format!("{self} ({rule})")
            }
            _ => self.to_string(),
        }
    }
}

impl std::fmt::Display for ApiFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.status {
            Some(s) => write!(f, "HTTP {s}: {}", self.message),
            None => write!(f, "{}", self.message),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_servers_error_body_is_read_as_typed() {
        let a = ApiFailure::from_response(
            422,
            r#"{"error":"invalid parameter `k1`: must be finite and > 0","field":"k1","rule":"must be finite and > 0"}"#,
        );
        assert_eq!(a.field.as_deref(), Some("k1"));
        assert_eq!(a.message, "invalid parameter `k1`: must be finite and > 0");
        // No other shape is guessed: shown as it came.
        let b = ApiFailure::from_response(422, r#"{"message":"nope"}"#);
        assert_eq!(
            (b.message.as_str(), b.field),
            (r#"{"message":"nope"}"#, None)
        );
        let c = ApiFailure::from_response(500, "boom\nstack");
        assert_eq!(c.message, "boom");
        assert_eq!(c.to_string(), "HTTP 500: boom");
        assert_eq!(ApiFailure::from_response(404, "").message, "HTTP 404");
    }
}

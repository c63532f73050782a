//! Why a request failed, with the server's own words when it gave some.

use serde_json::Value;

/// A failed request: no answer, or a non-2xx answer.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ApiFailure {
    /// The HTTP status, if the server answered at all.
    pub status: Option<u16>,
    /// What to show: the server's message, or the transport error.
    pub message: String,
    /// The parameter the server names as the culprit, if any.
    pub field: Option<String>,
}

impl ApiFailure {
    /// The server could not be reached (or the answer could not be read).
    #[must_use]
    pub fn transport(message: impl Into<String>) -> Self {
        Self {
            status: None,
            message: message.into(),
            field: None,
        }
    }

    /// A non-2xx answer. A JSON body's `message` (or `error`, the server's
    /// shape `{"error", "field", "rule"}`, or else `field` + `rule`) becomes
    /// the message, also when nested under `error`; any other body is shown
    /// as it is, cut to a line.
    #[must_use]
    pub fn from_response(status: u16, body: &str) -> Self {
        let json: Option<Value> = serde_json::from_str(body).ok();
        let inner = json.as_ref().map(|v| match v.get("error") {
            Some(e @ Value::Object(_)) => e,
            _ => v,
        });
        let text = |key: &str| inner.and_then(|v| v.get(key)).and_then(Value::as_str);
        let field = text("field").map(str::to_owned);
        let message = match (text("message"), text("error"), text("rule")) {
            (Some(m), _, _) | (None, Some(m), _) => m.to_owned(),
            (None, None, Some(rule)) => match &field {
                Some(f) => format!("invalid parameter `{f}`: {rule}"),
                None => rule.to_owned(),
            },
            (None, None, None) => {
                let line = body.lines().next().unwrap_or_default().trim();
                if line.is_empty() {
                    format!("HTTP {status}")
                } else {
                    line.chars().take(200).collect()
                }
            }
        };
        Self {
            status: Some(status),
            message,
            field,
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
    fn server_messages_are_found_in_the_usual_shapes() {
        let a = ApiFailure::from_response(
            422,
            r#"{"error":"invalid parameter `k1`: must be finite and > 0","field":"k1","rule":"must be finite and > 0"}"#,
        );
        assert_eq!(a.field.as_deref(), Some("k1"));
        assert_eq!(a.message, "invalid parameter `k1`: must be finite and > 0");
        let b = ApiFailure::from_response(422, r#"{"error":{"field":"f0","rule":"must be > 1"}}"#);
        assert_eq!(b.message, "invalid parameter `f0`: must be > 1");
        let c = ApiFailure::from_response(500, "boom\nstack");
        assert_eq!(c.message, "boom");
        assert_eq!(c.to_string(), "HTTP 500: boom");
        assert_eq!(ApiFailure::from_response(404, "").message, "HTTP 404");
    }
}

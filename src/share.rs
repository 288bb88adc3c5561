//! Share the whole design and view state in a URL fragment: `#v1=<base64url(JSON)>`.
//! Versioned so that a later schema can still read (or clearly refuse) old links. Encoding and
//! decoding only: whether the design builds is for whoever installs it to find out.

use base64::engine::general_purpose::URL_SAFE_NO_PAD;
use base64::Engine as _;

use crate::state::SharedState;

const PREFIX: &str = "v1=";

/// The fragment (without '#') for a state.
pub fn encode(state: &SharedState) -> String {
    let json = serde_json::to_string(state).unwrap_or_default();
    format!("{PREFIX}{}", URL_SAFE_NO_PAD.encode(json.as_bytes()))
}

/// The state fragment in a whole link (`…#v1=…`) or a bare fragment (`v1=…`), if `text` is one.
pub fn state_fragment(text: &str) -> Option<&str> {
    match text.split_once('#') {
        Some((_, fragment)) => fragment.starts_with(PREFIX).then_some(fragment),
        None => text.starts_with(PREFIX).then_some(text),
    }
}

/// Parse a fragment (with or without '#'); a clear message for anything unknown or garbled.
pub fn decode(fragment: &str) -> Result<SharedState, String> {
    let f = fragment.trim_start_matches('#');
    let Some(payload) = f.strip_prefix(PREFIX) else {
        let version = f.split('=').next().unwrap_or("");
        return Err(format!(
            "this link's state format '{version}' is not known (expected v1); showing the default preset"
        ));
    };
    let bytes = URL_SAFE_NO_PAD
        .decode(payload)
        .map_err(|e| format!("the link is damaged ({e}); showing the default preset"))?;
    let text = String::from_utf8(bytes)
        .map_err(|_| "the link is damaged (not UTF-8); showing the default preset".to_string())?;
    serde_json::from_str(&text)
        .map_err(|e| format!("the link's design is invalid ({e}); showing the default preset"))
}

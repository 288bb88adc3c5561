//! Share the whole design and view state in a URL fragment: `#v1=<base64url(JSON)>`.
//! Versioned so that a later schema can still read (or clearly refuse) old links. Encoding and
//! decoding only: whether the design builds is for whoever installs it to find out.
//!
//! A link carries no measured data: a design with an `frf` factor gets no link, and neither does
//! one whose link would be longer than [`LINK_MAX_CHARS`] (a fitted model of order 40 is about
//! 13 000); [`refusal`] says so, and to save the design JSON instead.

use base64::engine::general_purpose::URL_SAFE_NO_PAD;
use base64::Engine as _;

use resetlab_core::catalogue::FactorSpec;
use resetlab_core::design::Design;

use crate::state::SharedState;

const PREFIX: &str = "v1=";

/// The longest link fragment made (32 KiB: every browser opens it; chat programs and mail may
/// break longer ones).
pub const LINK_MAX_CHARS: usize = 32 * 1024;

/// Why `state` gets no link (the notice for the user), or `None` when it does.
pub fn refusal(state: &SharedState) -> Option<String> {
    if holds_data(&state.design) {
        return Some(
            "the measured FRF is not in the link: save the design JSON instead (it keeps the data); no link was copied"
                .into(),
        );
    }
    let n = encode(state).len();
    (n > LINK_MAX_CHARS).then(|| {
        format!(
            "the design is too large for a link ({n} characters, at most {LINK_MAX_CHARS}): save the design JSON instead; no link was copied"
        )
    })
}

/// Whether any block of the design holds measured data.
pub fn holds_data(d: &Design) -> bool {
    let Some(l) = &d.loop_ else {
        return false;
    };
    let blocks = [&l.c_pre, &l.c_s, &l.c_par, &l.c_pos];
    (blocks.iter().filter_map(|b| b.as_ref()))
        .chain(std::iter::once(&l.plant))
        .flat_map(|b| &b.factors)
        .any(|f| matches!(f, FactorSpec::Frf(_)))
}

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

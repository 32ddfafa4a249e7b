//! "Did you mean" suggestions by edit distance. A candidate is suggested only when it is
//! within [`MAX_DISTANCE_RATIO`] of the typed name's length (at least one edit), so wildly
//! different names are not proposed.

/// Largest accepted distance as a fraction of the typed name's length.
pub const MAX_DISTANCE_RATIO: f64 = 0.34;

/// Edits always accepted regardless of length (so `mas` finds `mass`).
pub const MIN_ALLOWED_DISTANCE: usize = 1;

/// The closest candidate to `typed`, if close enough. Case differences count as half an edit
/// (exact case-insensitive matches are always suggested).
pub fn closest<'a>(typed: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit =
        ((typed.chars().count() as f64 * MAX_DISTANCE_RATIO) as usize).max(MIN_ALLOWED_DISTANCE);
    let lower = typed.to_lowercase();
    let mut best: Option<(usize, &str)> = None;
    for c in candidates {
        if c == typed {
            continue;
        }
        let d = if c.to_lowercase() == lower {
            0
        } else {
            strsim::damerau_levenshtein(&lower, &c.to_lowercase())
        };
        if d <= limit && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}

/// `"did you mean `x`?"` or the list of allowed names when nothing is close.
pub fn help_for<'a>(typed: &str, candidates: &[&'a str], what: &str) -> (Option<&'a str>, String) {
    match closest(typed, candidates.iter().copied()) {
        Some(c) => (Some(c), format!("did you mean `{c}`?")),
        None if candidates.is_empty() => (None, format!("no {what} is defined here")),
        None => {
            let mut list: Vec<&str> = candidates.to_vec();
            list.sort_unstable();
            list.dedup();
            let shown: Vec<String> = list.iter().take(12).map(|c| format!("`{c}`")).collect();
            let more = if list.len() > 12 { ", ..." } else { "" };
            (None, format!("expected one of {}{more}", shown.join(", ")))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_close_names_only() {
        let c = ["mass", "inertia", "damping", "friction"];
        assert_eq!(closest("mas", c), Some("mass"));
        assert_eq!(closest("dampign", c), Some("damping"));
        assert_eq!(closest("Mass", c), Some("mass"));
        assert_eq!(closest("colour", c), None);
        assert_eq!(closest("LF_FOTO", ["LF_FOOT", "RF_FOOT"]), Some("LF_FOOT"));
    }
}

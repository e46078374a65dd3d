//! The sign dictionary: the entry format (`assets/signs/README.md`), its checks, and the built-in
//! signs embedded at build time (`build.rs` lists `assets/signs/*.json`) and loaded on first start.

use serde::{Deserialize, Serialize};
use signmotion_core::demo::Demonstration;

use crate::engine::Engine;
use crate::error::ApiError;
use crate::store::{now, DemoRow, SignRow, Store};

/// The built-in signs, `(file name, JSON)`: every file of `assets/signs/` (a test checks that none is
/// missing from this list).
pub static SIGNS: &[(&str, &str)] = &[
    ("book.json", include_str!("../assets/signs/book.json")),
    ("finish.json", include_str!("../assets/signs/finish.json")),
    ("friend.json", include_str!("../assets/signs/friend.json")),
    ("hello.json", include_str!("../assets/signs/hello.json")),
    ("help.json", include_str!("../assets/signs/help.json")),
    ("more.json", include_str!("../assets/signs/more.json")),
    ("nice.json", include_str!("../assets/signs/nice.json")),
    ("no.json", include_str!("../assets/signs/no.json")),
    ("please.json", include_str!("../assets/signs/please.json")),
    ("school.json", include_str!("../assets/signs/school.json")),
    ("sign.json", include_str!("../assets/signs/sign.json")),
    (
        "thank-you.json",
        include_str!("../assets/signs/thank-you.json"),
    ),
    (
        "together.json",
        include_str!("../assets/signs/together.json"),
    ),
    ("want.json", include_str!("../assets/signs/want.json")),
    ("yes.json", include_str!("../assets/signs/yes.json")),
];

/// A dictionary entry as written in `assets/signs/*.json` and sent to `POST`/`PUT /v1/signs`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SignDoc {
    /// URL-safe id: lowercase letters, digits and `-`, 1 to 64 characters. Optional in `PUT` (the path's).
    #[serde(default)]
    pub slug: Option<String>,
    /// The sign's gloss (conventionally upper case: `THANK-YOU`).
    pub gloss: String,
    /// Sign language, e.g. `ASL`, `DGS`, `CSL`.
    pub language: String,
    /// What it means, in English.
    pub meaning: String,
    /// Free tags for filtering (`one-handed`, `two-handed`, `contact`, `greeting`, ...).
    #[serde(default)]
    pub tags: Vec<String>,
    /// Where the motion comes from: `synthetic` (authored), `mocap`, `video`, ...
    pub provenance: String,
    /// How it was made and what it simplifies.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// The motion.
    pub demonstration: Demonstration,
}

/// Longest gloss (characters).
pub const MAX_GLOSS: usize = 64;
/// Longest language name.
pub const MAX_LANGUAGE: usize = 32;
/// Longest meaning or provenance.
pub const MAX_TEXT: usize = 1000;
/// Longest description.
pub const MAX_DESCRIPTION: usize = 10_000;

/// A text of at most `max` characters without control characters (a line break or tab allowed
/// in the longer texts only).
fn check_text(path: &str, v: &str, max: usize) -> Result<(), ApiError> {
    let bad = |message: String| ApiError::InvalidBody {
        path: path.into(),
        message,
        frame: None,
    };
    let n = v.chars().count();
    if n > max {
        return Err(bad(format!("{n} characters; at most {max} are accepted")));
    }
    let multiline = max > MAX_TEXT;
    if let Some(c) = v
        .chars()
        .find(|c| c.is_control() && !(multiline && (*c == '\n' || *c == '\t')))
    {
        return Err(bad(format!("contains the control character {c:?}")));
    }
    Ok(())
}

/// Checks what the JSON shape does not: slug, non-empty texts, tags, and the demonstration itself
/// (which it replaces by its normalised copy).
pub fn check(doc: &mut SignDoc, engine: &Engine) -> Result<(), ApiError> {
    let bad = |path: &str, message: &str| ApiError::InvalidBody {
        path: path.into(),
        message: message.into(),
        frame: None,
    };
    match &doc.slug {
        Some(s) if !valid_slug(s) => {
            return Err(bad(
                "slug",
                "must be 1-64 characters of a-z, 0-9 and '-', starting with a letter or digit",
            ))
        }
        None => return Err(bad("slug", "missing")),
        _ => {}
    }
    for (path, v, max) in [
        ("gloss", &doc.gloss, MAX_GLOSS),
        ("language", &doc.language, MAX_LANGUAGE),
        ("meaning", &doc.meaning, MAX_TEXT),
        ("provenance", &doc.provenance, MAX_TEXT),
    ] {
        if v.trim().is_empty() {
            return Err(bad(path, "must not be empty"));
        }
        check_text(path, v, max)?;
    }
    if let Some(d) = &doc.description {
        check_text("description", d, MAX_DESCRIPTION)?;
    }
    for (i, t) in doc.tags.iter().enumerate() {
        // Characters, as `openapi.yaml`'s maxLength counts them (not UTF-8 bytes).
        if t.trim().is_empty() || t.chars().count() > 64 {
            return Err(bad(&format!("tags[{i}]"), "tags are 1-64 characters"));
        }
    }
    doc.demonstration = engine
        .validate(&doc.demonstration, &Default::default())
        .map_err(|mut e| {
            e.path = format!("demonstration.{}", e.path);
            ApiError::InvalidDemonstration(e)
        })?;
    Ok(())
}

pub fn valid_slug(s: &str) -> bool {
    (1..=64).contains(&s.len())
        && s.bytes()
            .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'-')
        && !s.starts_with('-')
}

/// The demonstration's summary row.
pub fn demo_row(demo: &Demonstration) -> DemoRow {
    let duration = match (demo.frames.first(), demo.frames.last()) {
        (Some(a), Some(b)) => b.t - a.t,
        _ => 0.0,
    };
    DemoRow {
        id: uuid::Uuid::new_v4().to_string(),
        name: demo.name.clone(),
        source: demo.source.clone(),
        frames: demo.frames.len() as i64,
        duration,
        created_at: now(),
        warnings: (!demo.warnings.is_empty())
            .then(|| serde_json::to_string(&demo.warnings).expect("warnings serialise")),
    }
}

/// The rows to store for an entry.
pub fn rows(doc: &SignDoc, builtin: bool) -> anyhow::Result<(SignRow, DemoRow, String)> {
    let demo = demo_row(&doc.demonstration);
    let body = serde_json::to_string(&doc.demonstration)?;
    let t = now();
    let sign = SignRow {
        slug: doc.slug.clone().unwrap_or_default(),
        gloss: doc.gloss.clone(),
        language: doc.language.clone(),
        meaning: doc.meaning.clone(),
        tags: doc.tags.clone(),
        provenance: serde_json::json!({"kind": doc.provenance, "description": doc.description}),
        demonstration_id: demo.id.clone(),
        builtin,
        created_at: t.clone(),
        updated_at: t,
    };
    Ok((sign, demo, body))
}

/// Parses and checks the built-in signs; a broken file is reported, not loaded.
pub fn builtin(engine: &Engine) -> (Vec<SignDoc>, Vec<String>) {
    let mut ok = Vec::new();
    let mut errors = Vec::new();
    for (file, text) in SIGNS {
        match crate::error::parse_json::<SignDoc>(text.as_bytes())
            .and_then(|mut d| check(&mut d, engine).map(|_| d))
        {
            Ok(d) => ok.push(d),
            Err(e) => errors.push(format!("assets/signs/{file}: {e}")),
        }
    }
    (ok, errors)
}

/// Loads the built-in signs not loaded before into the store. Returns how many were loaded.
pub fn seed(store: &Store, engine: &Engine) -> anyhow::Result<usize> {
    let (docs, errors) = builtin(engine);
    for e in &errors {
        tracing::error!("built-in sign not loaded: {e}");
    }
    let rows = docs
        .iter()
        .map(|d| rows(d, true))
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok(store.seed_signs(&rows)?.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_sign_file_is_embedded() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/signs");
        let mut files: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|f| f.ends_with(".json"))
            .collect();
        files.sort();
        let embedded: Vec<&str> = SIGNS.iter().map(|(f, _)| *f).collect();
        assert_eq!(embedded, files, "add new files of assets/signs to SIGNS");
    }

    #[test]
    fn builtin_signs_parse_and_validate() {
        let (ok, errors) = builtin(&Engine::new());
        assert!(errors.is_empty(), "{errors:#?}");
        assert_eq!(ok.len(), SIGNS.len());
        for (doc, (file, _)) in ok.iter().zip(SIGNS) {
            assert_eq!(
                format!("{}.json", doc.slug.as_deref().unwrap()),
                *file,
                "slug is the file stem"
            );
        }
    }

    #[test]
    fn slugs() {
        assert!(valid_slug("thank-you") && valid_slug("a1"));
        assert!(!valid_slug("") && !valid_slug("-x") && !valid_slug("Hello") && !valid_slug("a b"));
        assert!(!valid_slug(&"a".repeat(65)));
    }
}

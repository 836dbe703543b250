//! Official grades: a run that cannot be edited into a pass.
//!
//! The station (`tvc serve`) holds an Ed25519 key that never leaves it (made once beside
//! the server's data, or given with `--signing-key`). With each saved run it writes a
//! signature file, `STEM.sig.toml`, beside the saved session: the SHA-256 digest of the
//! session and of every file of the run (its recording, its event log), signed. `tvc replay`
//! checks it: the same bytes under a signature of a trusted station key is an official
//! grade; any byte changed, a file gone, or another key is "edited: not an official
//! grade"; no signature at all is practice (a trainee's own console signs nothing).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use ed25519_dalek::{Signature, Signer, SigningKey, Verifier, VerifyingKey};
use sha2::{Digest, Sha256};

/// The signature file's format, and the first line of what is signed.
pub const FORMAT: &str = "tvc-signed-run/1";

/// The station's key.
pub struct StationKey {
    key: SigningKey,
}

impl std::fmt::Debug for StationKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "StationKey({})", fingerprint(&self.key.verifying_key()))
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().fold(String::with_capacity(bytes.len() * 2), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

fn unhex<const N: usize>(text: &str) -> Option<[u8; N]> {
    let text = text.trim();
    if text.len() != 2 * N || !text.is_ascii() {
        return None;
    }
    let mut out = [0u8; N];
    for (i, o) in out.iter_mut().enumerate() {
        *o = u8::from_str_radix(&text[2 * i..2 * i + 2], 16).ok()?;
    }
    Some(out)
}

/// A key's short name: the first 16 hex digits of its SHA-256.
#[must_use]
pub fn fingerprint(key: &VerifyingKey) -> String {
    hex(&Sha256::digest(key.as_bytes())[..8])
}

/// A public key from its 64 hex digits (a `station.pub` file).
///
/// # Errors
/// Not 32 bytes of hex, or not a point of the curve.
pub fn public_key(text: &str) -> Result<VerifyingKey, String> {
    let bytes = unhex::<32>(text).ok_or("a station key is 64 hex digits")?;
    VerifyingKey::from_bytes(&bytes).map_err(|e| format!("not an Ed25519 public key: {e}"))
}

impl StationKey {
    /// The key in `path` (64 hex digits), or a new one made there (readable by its owner
    /// only) with its public half beside it as `PATH.pub`.
    ///
    /// # Errors
    /// The file cannot be read or written, or does not hold a key.
    pub fn load_or_create(path: &Path) -> Result<Self, String> {
        let named = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
        let key = if path.exists() {
            let text = std::fs::read_to_string(path).map_err(|e| named(&e))?;
            SigningKey::from_bytes(&unhex::<32>(&text).ok_or_else(|| named(&"not a station key (64 hex digits)"))?)
        } else {
            let mut seed = [0u8; 32];
            getrandom::fill(&mut seed).map_err(|e| named(&format!("no random numbers from the system: {e}")))?;
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir).map_err(|e| named(&e))?;
            }
            write_private(path, &format!("{}\n", hex(&seed))).map_err(|e| named(&e))?;
            SigningKey::from_bytes(&seed)
        };
        let station = Self { key };
        let public = public_path(path);
        std::fs::write(&public, format!("{}\n", station.public_hex()))
            .map_err(|e| format!("{}: {e}", public.display()))?;
        Ok(station)
    }

    /// The public half, 64 hex digits.
    #[must_use]
    pub fn public_hex(&self) -> String {
        hex(self.key.verifying_key().as_bytes())
    }

    /// The public half's short name.
    #[must_use]
    pub fn fingerprint(&self) -> String {
        fingerprint(&self.key.verifying_key())
    }

    /// Sign a training record's digest (`tvc-records`): the public key and the signature,
    /// both in hex.
    #[must_use]
    pub fn sign_record(&self, digest: &[u8; 32]) -> (String, String) {
        let mut message = format!("{RECORD_FORMAT}\n").into_bytes();
        message.extend_from_slice(digest);
        (self.public_hex(), hex(&self.key.sign(&message).to_bytes()))
    }

    /// Sign a saved run: the session file and `files` beside it (the recording, the event
    /// log), digested as they are now. Writes `STEM.sig.toml` beside the session and
    /// returns its path.
    ///
    /// # Errors
    /// A file cannot be read, or the signature cannot be written.
    pub fn sign_run(&self, session: &Path, files: &[PathBuf]) -> Result<PathBuf, String> {
        let mut digests = vec![digest_of(session)?];
        for f in files {
            digests.push(digest_of(f)?);
        }
        let public = self.public_hex();
        let message = message(&public, &digests);
        let signature = self.key.sign(message.as_bytes());
        let mut text =
            format!("format = \"{FORMAT}\"\nkey = \"{public}\"\nsignature = \"{}\"\n", hex(&signature.to_bytes()));
        for (name, sha) in &digests {
            let _ = write!(text, "\n[[files]]\nname = {}\nsha256 = \"{sha}\"\n", toml_string(name));
        }
        let path = signature_path(session);
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(path)
    }
}

/// What a training record's signature signs: this line, then the record's digest.
pub const RECORD_FORMAT: &str = "tvc-signed-record/1";

/// Whether `signature` (hex) by `key` (hex) signs a record's `digest`.
#[must_use]
pub fn verify_record(key: &str, digest: &[u8; 32], signature: &str) -> bool {
    let (Ok(key), Some(bytes)) = (public_key(key), unhex::<64>(signature)) else { return false };
    let mut message = format!("{RECORD_FORMAT}\n").into_bytes();
    message.extend_from_slice(digest);
    key.verify(&message, &Signature::from_bytes(&bytes)).is_ok()
}

/// Where a key's public half is written: `station.key` → `station.key.pub`.
#[must_use]
pub fn public_path(key: &Path) -> PathBuf {
    let mut name = key.file_name().map(std::ffi::OsStr::to_os_string).unwrap_or_default();
    name.push(".pub");
    key.with_file_name(name)
}

/// Where a saved run's signature is: `ada-session.toml` → `ada-session.sig.toml`.
#[must_use]
pub fn signature_path(session: &Path) -> PathBuf {
    let stem = session.file_stem().map_or_else(|| "session".into(), |s| s.to_string_lossy().into_owned());
    session.with_file_name(format!("{stem}.sig.toml"))
}

fn write_private(path: &Path, text: &str) -> std::io::Result<()> {
    use std::io::Write as _;
    let mut options = std::fs::OpenOptions::new();
    options.write(true).create_new(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt as _;
        options.mode(0o600);
    }
    let mut f = options.open(path)?;
    f.write_all(text.as_bytes())?;
    f.sync_all()
}

fn toml_string(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

/// A file's name (as the signature names it: beside the session) and SHA-256.
fn digest_of(path: &Path) -> Result<(String, String), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let name = path.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    Ok((name, hex(&Sha256::digest(&bytes))))
}

/// What is signed: the format, the key, and each file's name and digest, a line each.
fn message(public: &str, digests: &[(String, String)]) -> String {
    let mut m = format!("{FORMAT}\nkey {public}\n");
    for (name, sha) in digests {
        let _ = writeln!(m, "{sha}  {name}");
    }
    m
}

/// What a saved run is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Standing {
    /// Signed by a trusted station key and unchanged: an official grade.
    Official {
        /// The key's fingerprint.
        key: String,
    },
    /// Changed since it was signed, a file missing, a bad signature or an untrusted key:
    /// not an official grade.
    Edited {
        /// Why, in words.
        why: String,
    },
    /// No signature: a run on a trainee's own console.
    Practice,
}

impl std::fmt::Display for Standing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Standing::Official { key } => write!(f, "official, unchanged (signed by station key {key})"),
            Standing::Edited { why } => write!(f, "edited: not an official grade ({why})"),
            Standing::Practice => write!(f, "practice: unsigned"),
        }
    }
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct SignatureFile {
    format: String,
    key: String,
    signature: String,
    files: Vec<SignedFile>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct SignedFile {
    name: String,
    sha256: String,
}

/// The station keys a replay trusts: those given, else the `station.key.pub` found in the
/// run's folder or the folders above it (where `tvc serve` keeps its key beside its data).
#[must_use]
pub fn trusted_beside(session: &Path) -> Vec<VerifyingKey> {
    let mut out = Vec::new();
    let mut dir = session.parent();
    for _ in 0..4 {
        let Some(d) = dir else { break };
        let d = if d.as_os_str().is_empty() { Path::new(".") } else { d };
        if let Ok(text) = std::fs::read_to_string(d.join("station.key.pub"))
            && let Ok(k) = public_key(&text)
        {
            out.push(k);
        }
        dir = d.parent();
    }
    out
}

/// Check a saved run against its signature and the keys trusted.
#[must_use]
pub fn standing(session: &Path, trusted: &[VerifyingKey]) -> Standing {
    let sig = signature_path(session);
    let Ok(text) = std::fs::read_to_string(&sig) else { return Standing::Practice };
    let edited = |why: String| Standing::Edited { why };
    let file: SignatureFile = match toml::from_str(&text) {
        Ok(f) => f,
        Err(e) => return edited(format!("{}: {}", sig.display(), e.message())),
    };
    if file.format != FORMAT {
        return edited(format!("{}: format {:?}, not {FORMAT}", sig.display(), file.format));
    }
    let Ok(key) = public_key(&file.key) else { return edited("the signature's key is not a key".into()) };
    let Some(bytes) = unhex::<64>(&file.signature) else {
        return edited("the signature is not 64 bytes of hex".into());
    };
    let digests: Vec<(String, String)> = file.files.iter().map(|f| (f.name.clone(), f.sha256.clone())).collect();
    if key.verify(message(&file.key, &digests).as_bytes(), &Signature::from_bytes(&bytes)).is_err() {
        return edited("the signature does not match what it signs".into());
    }
    let session_name = session.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    if digests.first().is_none_or(|(name, _)| *name != session_name) {
        return edited(format!("the signature is not {session_name}'s"));
    }
    let dir = session.parent().unwrap_or_else(|| Path::new("."));
    for (name, sha) in &digests {
        // Names beside the session only: a signature cannot point elsewhere.
        if name.contains('/') || name.contains('\\') || name == ".." {
            return edited(format!("{name}: not a file beside the session"));
        }
        match digest_of(&dir.join(name)) {
            Ok((_, now)) if now == *sha => {}
            Ok(_) => return edited(format!("{name} differs from what the station signed")),
            Err(_) => return edited(format!("{name}, which the station signed, is missing")),
        }
    }
    if !trusted.iter().any(|k| k == &key) {
        return edited(format!("signed by key {}, which is not a trusted station's", fingerprint(&key)));
    }
    Standing::Official { key: fingerprint(&key) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("tvc-signing-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).expect("dir");
        d
    }

    #[test]
    fn a_signed_run_is_official_until_a_byte_changes() {
        let d = scratch("bytes");
        let key = StationKey::load_or_create(&d.join("station.key")).expect("key");
        let again = StationKey::load_or_create(&d.join("station.key")).expect("the same key again");
        assert_eq!(key.public_hex(), again.public_hex(), "made once, then read");
        let run = d.join("ada");
        std::fs::create_dir_all(&run).expect("dir");
        let session = run.join("ada-session.toml");
        let csv = run.join("rec.csv");
        std::fs::write(&session, "name = \"x\"\n").expect("write");
        std::fs::write(&csv, "t_s\n0\n").expect("write");
        key.sign_run(&session, std::slice::from_ref(&csv)).expect("sign");
        let trusted = trusted_beside(&session);
        assert_eq!(trusted.len(), 1, "the station's public key is found above the run");
        assert_eq!(standing(&session, &trusted), Standing::Official { key: key.fingerprint() });
        std::fs::write(&csv, "t_s\n1\n").expect("edit");
        assert!(matches!(standing(&session, &trusted), Standing::Edited { why } if why.contains("rec.csv differs")));
        std::fs::write(&csv, "t_s\n0\n").expect("restore");
        // Re-signed by another key: not the station's.
        let other = StationKey::load_or_create(&d.join("other.key")).expect("key");
        other.sign_run(&session, &[csv]).expect("sign");
        assert!(
            matches!(standing(&session, &trusted), Standing::Edited { why } if why.contains("not a trusted station's"))
        );
        std::fs::remove_file(signature_path(&session)).expect("rm");
        assert_eq!(standing(&session, &trusted), Standing::Practice);
        let _ = std::fs::remove_dir_all(d);
    }
}

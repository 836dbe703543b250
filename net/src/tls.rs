//! TLS for a station used beyond one machine: the server's certificate and key, and what a
//! console trusts.
//!
//! rustls with the ring provider (no C toolchain beyond what ring builds, no OpenSSL). The
//! server offers TLS 1.3 and 1.2 with rustls' safe defaults; a console trusts the
//! certificates in `--tls-ca` (a self-signed server certificate itself, or the CA that
//! signed it) or, without one, the system's roots.

use std::path::Path;
use std::sync::Arc;

use tokio_rustls::rustls;
use tokio_rustls::rustls::pki_types::pem::PemObject;
use tokio_rustls::rustls::pki_types::{CertificateDer, PrivateKeyDer, ServerName};

/// The largest certificate or key file read (a chain of a few certificates is a few kB).
pub const MAX_PEM_BYTES: u64 = 1 << 20;

// rustls 0.23.48 deprecates ring's provider for lacking the post-quantum key exchange that
// aws-lc-rs has; aws-lc-rs needs cmake and a long C build, beyond this project's CI budget.
// The classical suites and groups ring offers are rustls' safe defaults otherwise.
/// The TLS crypto provider: ring's (the one a client of an LRS uses too).
#[allow(deprecated)]
#[must_use]
pub fn provider() -> Arc<rustls::crypto::CryptoProvider> {
    Arc::new(rustls::crypto::ring::default_provider())
}

fn read_pem(path: &Path, what: &str) -> Result<Vec<u8>, String> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|e| format!("{}: {what}: {e}", path.display()))?;
    let mut bytes = Vec::new();
    file.take(MAX_PEM_BYTES + 1).read_to_end(&mut bytes).map_err(|e| format!("{}: {what}: {e}", path.display()))?;
    if bytes.len() as u64 > MAX_PEM_BYTES {
        return Err(format!("{}: {what}: larger than {} kB", path.display(), MAX_PEM_BYTES >> 10));
    }
    Ok(bytes)
}

fn certificates(path: &Path) -> Result<Vec<CertificateDer<'static>>, String> {
    let pem = read_pem(path, "certificate")?;
    let certs: Vec<_> = CertificateDer::pem_slice_iter(&pem)
        .collect::<Result<_, _>>()
        .map_err(|e| format!("{}: certificate: {e}", path.display()))?;
    if certs.is_empty() {
        return Err(format!("{}: no PEM certificate (-----BEGIN CERTIFICATE-----) in it", path.display()));
    }
    Ok(certs)
}

/// The server's TLS configuration from a PEM certificate chain and its PEM private key.
///
/// # Errors
/// A file cannot be read, holds no certificate or key, or the key does not fit the
/// certificate; the message names the file.
pub fn server_config(cert: &Path, key: &Path) -> Result<Arc<rustls::ServerConfig>, String> {
    let chain = certificates(cert)?;
    let key_pem = read_pem(key, "private key")?;
    let key_der =
        PrivateKeyDer::from_pem_slice(&key_pem).map_err(|e| format!("{}: private key: {e}", key.display()))?;
    let config = rustls::ServerConfig::builder_with_provider(provider())
        .with_safe_default_protocol_versions()
        .map_err(|e| e.to_string())?
        .with_no_client_auth()
        .with_single_cert(chain, key_der)
        .map_err(|e| format!("{} with {}: {e}", cert.display(), key.display()))?;
    Ok(Arc::new(config))
}

/// What a console trusts: the certificates in `ca` (PEM), or the system's roots without one.
///
/// # Errors
/// The file cannot be read or holds no certificate, or the system has no roots.
pub fn client_config(ca: Option<&Path>) -> Result<Arc<rustls::ClientConfig>, String> {
    let mut roots = rustls::RootCertStore::empty();
    match ca {
        Some(path) => {
            for c in certificates(path)? {
                roots.add(c).map_err(|e| format!("{}: certificate: {e}", path.display()))?;
            }
        }
        None => {
            let found = rustls_native_certs::load_native_certs();
            let (added, _) = roots.add_parsable_certificates(found.certs);
            if added == 0 {
                return Err("no system certificates to trust: name the server's with --tls-ca".into());
            }
        }
    }
    let config = rustls::ClientConfig::builder_with_provider(provider())
        .with_safe_default_protocol_versions()
        .map_err(|e| e.to_string())?
        .with_root_certificates(roots)
        .with_no_client_auth();
    Ok(Arc::new(config))
}

/// Where a console attaches: `host:port`, `ws://host:port` or `wss://host:port` (TLS).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Address {
    /// `host:port`, what the socket connects to.
    pub authority: String,
    /// The host alone, the name the server's certificate must carry.
    pub host: String,
    /// Whether the link is TLS.
    pub tls: bool,
}

impl Address {
    /// Parse an address as given on the command line.
    ///
    /// # Errors
    /// No port, an empty host, a path, or a scheme other than ws and wss.
    pub fn parse(text: &str) -> Result<Self, String> {
        let (tls, rest) = if let Some(r) = text.strip_prefix("wss://") {
            (true, r)
        } else if let Some(r) = text.strip_prefix("ws://") {
            (false, r)
        } else if text.contains("://") {
            return Err(format!("{text}: the scheme is ws:// or wss:// (TLS)"));
        } else {
            (false, text)
        };
        let authority = rest.strip_suffix('/').unwrap_or(rest);
        if authority.contains('/') {
            return Err(format!("{text}: an address is host:port, with no path"));
        }
        let Some((host, port)) = authority.rsplit_once(':') else {
            return Err(format!("{text}: give the port (host:port)"));
        };
        if port.parse::<u16>().is_err() {
            return Err(format!("{text}: the port {port:?} is not a number from 0 to 65535"));
        }
        let host = host.trim_start_matches('[').trim_end_matches(']');
        if host.is_empty() {
            return Err(format!("{text}: give the host (host:port)"));
        }
        Ok(Self { authority: authority.to_string(), host: host.to_string(), tls })
    }

    /// The name the server's certificate is checked against.
    ///
    /// # Errors
    /// The host is neither a DNS name nor an IP address.
    pub fn server_name(&self) -> Result<ServerName<'static>, String> {
        ServerName::try_from(self.host.clone()).map_err(|e| format!("{}: {e}", self.host))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn addresses_parse_with_and_without_a_scheme() {
        let a = Address::parse("127.0.0.1:7878").expect("plain");
        assert_eq!((a.authority.as_str(), a.host.as_str(), a.tls), ("127.0.0.1:7878", "127.0.0.1", false));
        let a = Address::parse("wss://station.local:7878/").expect("tls");
        assert_eq!((a.authority.as_str(), a.host.as_str(), a.tls), ("station.local:7878", "station.local", true));
        let a = Address::parse("ws://[::1]:7878").expect("ipv6");
        assert_eq!((a.host.as_str(), a.tls), ("::1", false));
        assert!(a.server_name().is_ok());
        for bad in ["http://x:1", "x", "x:port", ":7878", "wss://x:1/path"] {
            assert!(Address::parse(bad).is_err(), "{bad} accepted");
        }
    }

    #[test]
    fn certificate_files_that_are_not_pem_are_refused_by_name() {
        let dir = std::env::temp_dir().join(format!("tvc-tls-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let junk = dir.join("junk.pem");
        std::fs::write(&junk, "not a certificate").expect("write");
        let e = server_config(&junk, &junk).expect_err("junk accepted");
        assert!(e.contains("junk.pem") && e.contains("no PEM certificate"), "{e}");
        let e = client_config(Some(&dir.join("missing.pem"))).expect_err("missing accepted");
        assert!(e.contains("missing.pem"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

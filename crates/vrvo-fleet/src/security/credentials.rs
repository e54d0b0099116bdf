//! A run's throwaway certificate authority and its members' certificates (the launcher's; a
//! robot is given its files).

use std::path::{Path, PathBuf};

use rcgen::{
    BasicConstraints, CertificateParams, DistinguishedName, DnType, ExtendedKeyUsagePurpose, IsCa,
    Issuer, KeyPair, KeyUsagePurpose,
};

use super::{common_name, Member, MemberCredentials};

/// What went wrong making or reading credentials.
#[derive(Debug, thiserror::Error)]
pub enum SecurityError {
    /// Generating a key or a certificate failed.
    #[error("certificates: {0}")]
    Generate(String),
    /// Writing a file failed.
    #[error("writing {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// A fleet's credentials: one directory with the authority's certificate and every member's
/// certificate and key.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FleetCredentials {
    /// The directory.
    pub dir: PathBuf,
    /// The fleet's name.
    pub fleet: String,
    /// How many agents.
    pub agents: u32,
}

fn generate_error(e: rcgen::Error) -> SecurityError {
    SecurityError::Generate(e.to_string())
}

fn write(path: &Path, text: &str, private: bool) -> Result<(), SecurityError> {
    let err = |source| SecurityError::Write {
        path: path.to_owned(),
        source,
    };
    let mut options = std::fs::OpenOptions::new();
    options.write(true).create(true).truncate(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.mode(if private { 0o600 } else { 0o644 });
    }
    #[cfg(not(unix))]
    let _ = private;
    let mut f = options.open(path).map_err(err)?;
    std::io::Write::write_all(&mut f, text.as_bytes()).map_err(err)
}

impl FleetCredentials {
    /// Makes a certificate authority for fleet `fleet` and a certificate for each of its
    /// `agents` agents and for the monitor, valid for the names `hosts` (names or IP addresses the
    /// members are reached at; `localhost`, `127.0.0.1` and `::1` are always added), and writes
    /// them to `dir` (created if missing; keys readable by their owner only). The authority's key
    /// is not kept.
    pub fn generate(
        dir: &Path,
        fleet: &str,
        agents: u32,
        hosts: &[String],
    ) -> Result<Self, SecurityError> {
        std::fs::create_dir_all(dir).map_err(|source| SecurityError::Write {
            path: dir.to_owned(),
            source,
        })?;
        let mut ca = CertificateParams::new(Vec::<String>::new()).map_err(generate_error)?;
        let mut name = DistinguishedName::new();
        name.push(DnType::CommonName, format!("vrvo fleet {fleet} authority"));
        ca.distinguished_name = name;
        ca.is_ca = IsCa::Ca(BasicConstraints::Constrained(0));
        ca.key_usages = vec![KeyUsagePurpose::KeyCertSign, KeyUsagePurpose::CrlSign];
        let ca_key = KeyPair::generate().map_err(generate_error)?;
        let ca_cert = ca.self_signed(&ca_key).map_err(generate_error)?;
        write(&dir.join("ca.pem"), &ca_cert.pem(), false)?;
        let issuer = Issuer::new(ca, ca_key);
        let mut sans: Vec<String> = ["localhost", "127.0.0.1", "::1"]
            .iter()
            .map(|s| (*s).to_owned())
            .collect();
        sans.extend(hosts.iter().cloned());
        let members = (0..agents)
            .map(Member::Agent)
            .chain(std::iter::once(Member::Monitor));
        for member in members {
            let mut params = CertificateParams::new(sans.clone()).map_err(generate_error)?;
            let mut name = DistinguishedName::new();
            name.push(DnType::CommonName, common_name(fleet, member));
            params.distinguished_name = name;
            params.key_usages = vec![
                KeyUsagePurpose::DigitalSignature,
                KeyUsagePurpose::KeyEncipherment,
            ];
            params.extended_key_usages = vec![
                ExtendedKeyUsagePurpose::ServerAuth,
                ExtendedKeyUsagePurpose::ClientAuth,
            ];
            let key = KeyPair::generate().map_err(generate_error)?;
            let cert = params.signed_by(&key, &issuer).map_err(generate_error)?;
            let files = MemberCredentials::in_dir(dir, member);
            write(&files.certificate, &cert.pem(), false)?;
            write(&files.key, &key.serialize_pem(), true)?;
        }
        Ok(Self {
            dir: dir.to_owned(),
            fleet: fleet.to_owned(),
            agents,
        })
    }

    /// The files of `member`.
    pub fn member(&self, member: Member) -> MemberCredentials {
        MemberCredentials::in_dir(&self.dir, member)
    }
}

//! Development certificates and the configs that use them (`foresight certs`): a CA, one
//! certificate per identity (made with `rcgen`), the predictor's `foresight.toml` and its
//! Zenoh config with mutual TLS and the site's ACL ([`foresight_node::security::acl`]), a
//! Zenoh client config per camera, robot and `reader`, and optionally a separate router's.
//! For a deployment, a site uses its own PKI; the node checks whatever it is given
//! ([`foresight_node::security::check_zenoh`]).

use foresight_node::security::{acl, host_of, split_endpoint, Roles, SecurityError, PREDICTOR, READER, ROUTER};
use serde_json::{json, Value};
use std::net::IpAddr;
use std::path::{Path, PathBuf};

/// Why the certificates or configs could not be made.
#[derive(Debug, thiserror::Error)]
pub enum CertsError {
    #[error(transparent)]
    Security(#[from] SecurityError),
    #[error("endpoint `{0}` is not `tls/HOST:PORT`")]
    BadEndpoint(String),
    #[error("certificate for `{name}`: {source}")]
    Certificate { name: String, source: rcgen::Error },
    #[error("{}: {source}", path.display())]
    Write { path: PathBuf, source: std::io::Error },
}

/// What `foresight certs` writes.
#[derive(Debug, Clone)]
pub struct CertsSpec {
    pub out: PathBuf,
    pub roles: Roles,
    /// The predictor listens here (`tls/127.0.0.1:7447` by default).
    pub listen: String,
    /// The clients connect here (default: `listen`).
    pub connect: Option<String>,
    /// The scenario directory and interaction model the predictor's config names.
    pub scenario_dir: PathBuf,
    pub model_file: PathBuf,
    /// A separate router (`zenohd -c router.json5`) listens on `listen` and holds the
    /// ACL; the predictors connect to it as clients. Otherwise the predictor is the router.
    pub separate_router: bool,
}

/// The files written, by identity.
#[derive(Debug, Clone)]
pub struct Written {
    pub ca: PathBuf,
    pub config: PathBuf,
    pub predictor_zenoh: PathBuf,
    /// `router.json5`, the separate router's config (with `separate_router`).
    pub router: Option<PathBuf>,
    /// `NAME.json5` of every client identity (cameras, robots, `reader`).
    pub clients: Vec<(String, PathBuf)>,
}

fn absolute(path: &Path) -> Result<PathBuf, CertsError> {
    std::path::absolute(path).map_err(|source| CertsError::Write { path: path.into(), source })
}

fn write(path: &Path, text: &str, private: bool) -> Result<(), CertsError> {
    let err = |source| CertsError::Write { path: path.into(), source };
    std::fs::write(path, text).map_err(err)?;
    #[cfg(unix)]
    if private {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o600)).map_err(err)?;
    }
    #[cfg(not(unix))]
    let _ = private;
    Ok(())
}

fn json5_text(v: &Value) -> String {
    serde_json::to_string_pretty(v).expect("a JSON value serializes") + "\n"
}

/// Generates a development CA and identities, and the configs that use them.
pub fn generate(spec: &CertsSpec) -> Result<Written, CertsError> {
    let out = absolute(&spec.out)?;
    std::fs::create_dir_all(&out).map_err(|source| CertsError::Write { path: out.clone(), source })?;
    let (listen_protocol, listen_address) = split_endpoint(&spec.listen)?;
    let connect = spec.connect.clone().unwrap_or_else(|| spec.listen.clone());
    let (_, connect_address) = split_endpoint(&connect)?;
    if listen_protocol != "tls" {
        return Err(CertsError::BadEndpoint(spec.listen.clone()));
    }
    let (ca_path, paths) = issue(spec, &out, [listen_address, connect_address])?;
    write_configs(spec, &out, &connect, &ca_path, &paths)
}

/// An identity's certificate and key files.
type Issued = (String, PathBuf, PathBuf);

/// The CA and one certificate per identity (the predictor first, then the router with
/// `separate_router`, the cameras, the robots and `reader`), written to `out`. The identity
/// clients connect to names the `addresses` they use.
fn issue(spec: &CertsSpec, out: &Path, addresses: [&str; 2]) -> Result<(PathBuf, Vec<Issued>), CertsError> {
    use rcgen::{
        BasicConstraints, CertificateParams, CertifiedIssuer, DnType, ExtendedKeyUsagePurpose, IsCa, KeyPair,
        KeyUsagePurpose,
    };
    let cert_err = |name: &str| {
        let name = name.to_owned();
        move |source| CertsError::Certificate { name, source }
    };

    let ca_key = KeyPair::generate().map_err(cert_err("ca"))?;
    let mut ca_params = CertificateParams::new(Vec::<String>::new()).map_err(cert_err("ca"))?;
    ca_params.distinguished_name.push(DnType::CommonName, format!("foresight {} development CA", spec.roles.site));
    ca_params.is_ca = IsCa::Ca(BasicConstraints::Unconstrained);
    ca_params.key_usages = vec![KeyUsagePurpose::KeyCertSign, KeyUsagePurpose::CrlSign];
    let ca = CertifiedIssuer::self_signed(ca_params, ca_key).map_err(cert_err("ca"))?;
    let ca_path = out.join("ca.pem");
    write(&ca_path, &ca.pem(), false)?;

    // The predictor's certificate names the addresses clients connect to.
    let mut names = vec!["localhost".to_owned(), "127.0.0.1".to_owned(), "::1".to_owned()];
    for address in addresses {
        let host = host_of(address);
        let unspecified = host.parse::<IpAddr>().is_ok_and(|ip| ip.is_unspecified());
        if !unspecified && !names.iter().any(|n| n == host) {
            names.push(host.to_owned());
        }
    }
    // The identity clients connect to carries the addresses: the router, or the predictor.
    let mut identities: Vec<(String, Vec<String>)> = if spec.separate_router {
        vec![(PREDICTOR.into(), vec![]), (ROUTER.into(), names)]
    } else {
        vec![(PREDICTOR.into(), names)]
    };
    identities.extend(spec.roles.cameras.iter().chain(&spec.roles.robots).map(|n| (n.clone(), vec![])));
    identities.push((READER.into(), vec![]));
    let mut paths = Vec::new();
    for (name, sans) in &identities {
        let key = KeyPair::generate().map_err(cert_err(name))?;
        let mut params = CertificateParams::new(sans.clone()).map_err(cert_err(name))?;
        params.distinguished_name.push(DnType::CommonName, name.as_str());
        params.key_usages = vec![KeyUsagePurpose::DigitalSignature, KeyUsagePurpose::KeyEncipherment];
        params.extended_key_usages = vec![ExtendedKeyUsagePurpose::ServerAuth, ExtendedKeyUsagePurpose::ClientAuth];
        let cert = params.signed_by(&key, &ca).map_err(cert_err(name))?;
        let (cert_path, key_path) = (out.join(format!("{name}.pem")), out.join(format!("{name}.key")));
        write(&cert_path, &cert.pem(), false)?;
        write(&key_path, &key.serialize_pem(), true)?;
        paths.push((name.clone(), cert_path, key_path));
    }
    Ok((ca_path, paths))
}

/// The predictor's `foresight.toml` and Zenoh config, the separate router's, and one
/// client config per camera, robot and `reader`, all with mutual TLS by the site's CA.
fn write_configs(
    spec: &CertsSpec,
    out: &Path,
    connect: &str,
    ca_path: &Path,
    paths: &[Issued],
) -> Result<Written, CertsError> {
    let s = |p: &Path| p.display().to_string();
    let ca_s = s(ca_path);

    // Mutual TLS with the site's CA; `side` is `connect` (a client) or `listen` (the router).
    let tls = |side: &str, cert: &Path, key: &Path| {
        let mut tls = json!({
            "root_ca_certificate": ca_s,
            "enable_mtls": true,
            "verify_name_on_connect": true,
            "close_link_on_expiration": true,
        });
        tls[format!("{side}_certificate")] = s(cert).into();
        tls[format!("{side}_private_key")] = s(key).into();
        json!({ "link": { "tls": tls } })
    };
    let no_scouting = json!({ "multicast": { "enabled": false }, "gossip": { "enabled": false } });
    let client_config = |cert: &Path, key: &Path| {
        json!({
            "mode": "client",
            "connect": { "endpoints": [connect] },
            "scouting": no_scouting,
            "transport": tls("connect", cert, key),
        })
    };
    let router_config = |cert: &Path, key: &Path| {
        json!({
            "mode": "router",
            "listen": { "endpoints": [spec.listen] },
            "scouting": no_scouting,
            "transport": tls("listen", cert, key),
            "access_control": acl(&spec.roles, spec.separate_router),
        })
    };
    let (_, predictor_cert, predictor_key) = &paths[0];
    let predictor_zenoh = out.join("predictor.json5");
    let router = if spec.separate_router {
        let (_, router_cert, router_key) = &paths[1];
        let router = out.join("router.json5");
        write(&router, &json5_text(&router_config(router_cert, router_key)), false)?;
        write(&predictor_zenoh, &json5_text(&client_config(predictor_cert, predictor_key)), false)?;
        Some(router)
    } else {
        write(&predictor_zenoh, &json5_text(&router_config(predictor_cert, predictor_key)), false)?;
        None
    };
    let first_client = if spec.separate_router { 2 } else { 1 };

    let toml_str = |p: &Path| Value::String(p.display().to_string()).to_string();
    let role = if spec.separate_router {
        format!(
            "a Zenoh client of the router on {connect} (router.json5: mutual TLS,\n# access control deny-by-default)"
        )
    } else {
        format!(
            "a Zenoh router listening with mutual TLS on {},\n# access control deny-by-default (predictor.json5)",
            spec.listen
        )
    };
    let config = format!(
        "# The predictor of site `{site}`: {role}. Generated by `foresight certs`.\n\
         site = \"{site}\"\n\n[scenario]\ndir = {scenario}\n\n[model]\nfile = {model}\n\n\
         [zenoh]\nconfig = {zenoh}\n",
        site = spec.roles.site,
        scenario = toml_str(&absolute(&spec.scenario_dir)?),
        model = toml_str(&absolute(&spec.model_file)?),
        zenoh = toml_str(&predictor_zenoh),
    );
    let config_path = out.join("foresight.toml");
    write(&config_path, &config, false)?;

    let mut clients = Vec::new();
    for (name, cert, key) in &paths[first_client..] {
        let path = out.join(format!("{name}.json5"));
        write(&path, &json5_text(&client_config(cert, key)), false)?;
        clients.push((name.clone(), path));
    }
    Ok(Written { ca: ca_path.to_owned(), config: config_path, predictor_zenoh, router, clients })
}

//! Security with Zenoh's own mechanisms: mutual TLS (`transport/link/tls`) and access
//! control (`access_control`, subjects by certificate common name). Nothing here does
//! cryptography: links and checks are Zenoh's (the development certificates of
//! `foresight certs` are made by the `foresight` package, with `rcgen`).
//!
//! - [`check_zenoh`]: before anything binds, refuses a configuration that listens on a
//!   non-loopback endpoint without TLS (unless allowed), or asks for a mechanism this
//!   binary is not built with.
//! - [`acl`]: the access-control rules of a site's roles.

use foresight_core::tracking::is_key_chunk;
use foresight_wire::keys::Keys;
use serde_json::{json, Value};
use std::net::IpAddr;

/// Link protocols this binary is built with (the zenoh features of the workspace).
pub(crate) const PROTOCOLS: [&str; 2] = ["tcp", "tls"];

/// The identity the predictor's certificate carries.
pub const PREDICTOR: &str = "predictor";
/// The identity allowed to subscribe to every belief (dashboards, robots that read beliefs).
pub const READER: &str = "reader";
/// The common name of a separate router's certificate (`foresight certs --router`).
pub const ROUTER: &str = "router";

/// What is wrong with a deployment's security, or with generating one.
#[derive(Debug, thiserror::Error)]
pub enum SecurityError {
    #[error(
        "refusing to listen on `{endpoint}` without TLS: it is not a loopback address, so anyone who \
         can reach it could read every belief and inject inputs. Listen on `tls/...` with certificates \
         (`foresight certs`), or set `[zenoh] allow_insecure = true` to accept this"
    )]
    Insecure { endpoint: String },
    #[error("zenoh configuration `{key}`: {reason}")]
    Unsupported { key: String, reason: String },
    #[error("`{name}` is not usable as {what}: it must be one key-expression chunk (no `/`, `*`, `$`, `?`, `#`, not empty, not starting with `@`) and not a reserved identity")]
    BadName { what: &'static str, name: String },
    #[error("`{name}` is given more than once (identities must be distinct)")]
    Duplicate { name: String },
    #[error("endpoint `{0}` is not `PROTOCOL/HOST:PORT`")]
    BadEndpoint(String),
}

// ---- checks of a Zenoh configuration --------------------------------------------------

/// The endpoints of a mode-dependent Zenoh value (`["..."]` or `{router: [...], ...}`).
fn endpoints(config: &zenoh::Config, key: &str, mode: &str) -> Result<Option<Vec<String>>, SecurityError> {
    let text =
        config.get_json(key).map_err(|e| SecurityError::Unsupported { key: key.into(), reason: e.to_string() })?;
    let value: Value = serde_json::from_str(&text).unwrap_or(Value::Null);
    let list = match value {
        Value::Array(items) => Some(items),
        Value::Object(mut by_mode) => match by_mode.remove(mode) {
            Some(Value::Array(items)) => Some(items),
            _ => None,
        },
        _ => None,
    };
    Ok(list.map(|items| items.into_iter().filter_map(|v| v.as_str().map(str::to_owned)).collect()))
}

/// `PROTOCOL/ADDRESS[?metadata][#config]` → (protocol, address).
pub fn split_endpoint(endpoint: &str) -> Result<(&str, &str), SecurityError> {
    let (protocol, rest) = endpoint.split_once('/').ok_or_else(|| SecurityError::BadEndpoint(endpoint.into()))?;
    let address = rest.split(['?', '#']).next().unwrap_or(rest);
    Ok((protocol, address))
}

/// The host of `HOST:PORT` or `[V6]:PORT`.
pub fn host_of(address: &str) -> &str {
    if let Some(v6) = address.strip_prefix('[') {
        return v6.split(']').next().unwrap_or(v6);
    }
    address.rsplit_once(':').map_or(address, |(host, _)| host)
}

/// Whether an endpoint's address is only reachable from this machine.
pub fn is_loopback(endpoint: &str) -> bool {
    let Ok((_, address)) = split_endpoint(endpoint) else { return false };
    let host = host_of(address);
    host == "localhost" || host.parse::<IpAddr>().is_ok_and(|ip| ip.is_loopback())
}

/// Checks a Zenoh configuration before the session is opened: every endpoint uses a link
/// protocol this binary has; no mechanism it lacks is asked for; and, unless
/// `allow_insecure`, every endpoint listened on is TLS or loopback. With no listen
/// endpoint configured, a peer or router listens on all interfaces (Zenoh's default):
/// that counts as non-loopback TCP.
pub fn check_zenoh(config: &zenoh::Config, allow_insecure: bool) -> Result<(), SecurityError> {
    let mode = config.get_json("mode").ok().and_then(|m| serde_json::from_str::<String>(&m).ok());
    let mode = mode.unwrap_or_else(|| "peer".into());
    let listen = endpoints(config, "listen/endpoints", &mode)?;
    let connect = endpoints(config, "connect/endpoints", &mode)?;
    for (key, list) in [("listen/endpoints", &listen), ("connect/endpoints", &connect)] {
        for ep in list.iter().flatten() {
            let (protocol, _) = split_endpoint(ep)?;
            if !PROTOCOLS.contains(&protocol) {
                return Err(SecurityError::Unsupported {
                    key: key.into(),
                    reason: format!(
                        "endpoint `{ep}` uses `{protocol}`, which this binary is not built with (it has {})",
                        PROTOCOLS.join(" and ")
                    ),
                });
            }
        }
    }
    for key in [
        "transport/auth/pubkey/public_key_pem",
        "transport/auth/pubkey/private_key_pem",
        "transport/auth/pubkey/public_key_file",
        "transport/auth/pubkey/private_key_file",
        "transport/auth/pubkey/known_keys_file",
    ] {
        if config.get_json(key).is_ok_and(|v| v != "null") {
            return Err(SecurityError::Unsupported {
                key: key.into(),
                reason: "public-key authentication is not built into this binary (it has TLS certificates \
                         and user/password)"
                    .into(),
            });
        }
    }
    if config.get_json("transport/unicast/compression/enabled").is_ok_and(|v| v == "true") {
        return Err(SecurityError::Unsupported {
            key: "transport/unicast/compression/enabled".into(),
            reason: "compression is not built into this binary".into(),
        });
    }
    let user = config.get_json("transport/auth/usrpwd/user").is_ok_and(|v| v != "null");
    let password = config.get_json("transport/auth/usrpwd/password").is_ok_and(|v| v != "null");
    if user != password {
        return Err(SecurityError::Unsupported {
            key: "transport/auth/usrpwd".into(),
            reason: "`user` and `password` must be given together".into(),
        });
    }
    if allow_insecure {
        return Ok(());
    }
    let listen = match listen {
        Some(list) if !list.is_empty() => list,
        _ if mode == "client" => vec![],
        _ => vec![if mode == "router" { "tcp/[::]:7447" } else { "tcp/[::]:0" }.to_owned()],
    };
    for ep in listen {
        let (protocol, _) = split_endpoint(&ep)?;
        if protocol != "tls" && !is_loopback(&ep) {
            return Err(SecurityError::Insecure { endpoint: ep });
        }
    }
    Ok(())
}

// ---- access control ---------------------------------------------------------------

/// The identities of one site: camera hosts (each a sensor id), robots (each a robot id).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Roles {
    pub site: String,
    pub cameras: Vec<String>,
    pub robots: Vec<String>,
}

impl Roles {
    /// Checks that every name is one key chunk, not reserved, and all are distinct.
    pub fn new(site: &str, cameras: Vec<String>, robots: Vec<String>) -> Result<Roles, SecurityError> {
        Keys::new(site).map_err(|_| SecurityError::BadName { what: "a site", name: site.into() })?;
        let mut seen = std::collections::HashSet::new();
        for (what, name) in cameras.iter().map(|n| ("a camera", n)).chain(robots.iter().map(|n| ("a robot", n))) {
            if !is_key_chunk(name)
                || name.starts_with('@')
                || name == PREDICTOR
                || name == READER
                || name == ROUTER
                || name == "ca"
            {
                return Err(SecurityError::BadName { what, name: name.clone() });
            }
            if !seen.insert(name.clone()) {
                return Err(SecurityError::Duplicate { name: name.clone() });
            }
        }
        Ok(Roles { site: site.into(), cameras, robots })
    }
}

fn rule(id: String, messages: &[&str], flow: &str, key_exprs: Vec<String>) -> Value {
    json!({ "id": id, "messages": messages, "flows": [flow], "permission": "allow", "key_exprs": key_exprs })
}

/// The `access_control` section for the router the identities connect to: the predictor
/// itself in router mode, or (`predictor_is_client`) a separate router, where the
/// `predictor` identity may do anything on its site's keys (every predictor of the site,
/// active or standby, connects with it). Deny by default; subjects by certificate common
/// name:
///
/// - camera `NAME`: puts on `detections/NAME`, `ranges/NAME`, `interactions/NAME`;
/// - robot `ID`: puts `robots/ID/state`, declares the liveliness token `alive/robot/ID`,
///   subscribes to `robots/ID/placement`;
/// - `reader`: subscribes to `beliefs/**`, queries `regions` and `beliefs/**` (the latest
///   belief of every person);
/// - a robot also queries its own `robots/ID/placement` (its latest placement);
/// - nobody else may put beliefs or placements or declare a queryable: only the
///   predictor's own session, which is the router, does.
pub fn acl(roles: &Roles, predictor_is_client: bool) -> Value {
    let keys = Keys::new(&roles.site).expect("checked by Roles::new");
    let mut rules = Vec::new();
    let mut subjects = Vec::new();
    let mut policies = Vec::new();
    if predictor_is_client {
        let everything = [
            "put",
            "delete",
            "declare_subscriber",
            "query",
            "declare_queryable",
            "reply",
            "liveliness_token",
            "declare_liveliness_subscriber",
            "liveliness_query",
        ];
        for flow in ["ingress", "egress"] {
            rules.push(rule(format!("predictor_{flow}"), &everything, flow, vec![keys.site_wide()]));
        }
        subjects.push(json!({ "id": "predictor", "cert_common_names": [PREDICTOR] }));
        policies.push(json!({ "rules": ["predictor_ingress", "predictor_egress"], "subjects": ["predictor"] }));
    }
    for cam in &roles.cameras {
        let inputs = vec![keys.detections(cam), keys.ranges(cam), keys.interactions(cam)];
        rules.push(rule(format!("camera_{cam}_put"), &["put"], "ingress", inputs.clone()));
        // Subscriber declarations that match its keys, so that its publishers see a match.
        rules.push(rule(format!("camera_{cam}_matching"), &["declare_subscriber"], "egress", inputs));
        subjects.push(json!({ "id": format!("camera_{cam}"), "cert_common_names": [cam] }));
        policies.push(json!({
            "rules": [format!("camera_{cam}_put"), format!("camera_{cam}_matching")],
            "subjects": [format!("camera_{cam}")],
        }));
    }
    for robot in &roles.robots {
        let (state, alive, placement) = (keys.robot_state(robot), keys.robot_alive(robot), keys.placement(robot));
        let ids = [
            format!("robot_{robot}_state"),
            format!("robot_{robot}_alive"),
            format!("robot_{robot}_placement_sub"),
            format!("robot_{robot}_placement"),
            format!("robot_{robot}_matching"),
        ];
        rules.push(rule(ids[0].clone(), &["put"], "ingress", vec![state.clone()]));
        rules.push(rule(ids[1].clone(), &["liveliness_token"], "ingress", vec![alive]));
        // Its placements, and its latest one asked for at start (the late joiners' queryable).
        rules.push(rule(ids[2].clone(), &["declare_subscriber", "query"], "ingress", vec![placement.clone()]));
        rules.push(rule(ids[3].clone(), &["put", "reply"], "egress", vec![placement]));
        rules.push(rule(ids[4].clone(), &["declare_subscriber"], "egress", vec![state]));

        subjects.push(json!({ "id": format!("robot_{robot}"), "cert_common_names": [robot] }));
        policies.push(json!({ "rules": ids, "subjects": [format!("robot_{robot}")] }));
    }
    let beliefs = keys.belief("**");
    rules.push(rule("reader_subscribe".into(), &["declare_subscriber"], "ingress", vec![beliefs.clone()]));
    rules.push(rule("reader_beliefs".into(), &["put"], "egress", vec![beliefs]));
    // The regions, and every person's latest belief (the late joiners' queryable).
    let queried = vec![keys.regions(), keys.all_beliefs()];
    rules.push(rule("reader_query".into(), &["query"], "ingress", queried.clone()));
    rules.push(rule("reader_reply".into(), &["reply"], "egress", queried));
    subjects.push(json!({ "id": "reader", "cert_common_names": [READER] }));
    policies.push(json!({
        "rules": ["reader_subscribe", "reader_beliefs", "reader_query", "reader_reply"],
        "subjects": ["reader"],
    }));
    json!({
        "enabled": true,
        "default_permission": "deny",
        "rules": rules,
        "subjects": subjects,
        "policies": policies,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config(json: &str) -> zenoh::Config {
        zenoh::Config::from_json5(json).unwrap()
    }

    #[test]
    fn loopback_is_recognised() {
        for ep in ["tcp/127.0.0.1:7447", "tcp/localhost:1", "tcp/[::1]:7447", "tls/127.0.0.2:7447#iface=lo"] {
            assert!(is_loopback(ep), "{ep}");
        }
        for ep in ["tcp/0.0.0.0:7447", "tcp/[::]:7447", "tcp/10.0.0.5:7447", "tcp/example.org:1", "garbage"] {
            assert!(!is_loopback(ep), "{ep}");
        }
    }

    #[test]
    fn plain_tcp_beyond_loopback_is_refused_unless_allowed() {
        let open = config(r#"{ mode: "peer", listen: { endpoints: ["tcp/0.0.0.0:7447"] } }"#);
        let e = check_zenoh(&open, false).unwrap_err().to_string();
        assert!(e.contains("TLS") && e.contains("tcp/0.0.0.0:7447") && e.contains("allow_insecure"), "{e}");
        assert!(check_zenoh(&open, true).is_ok());
        // Zenoh's default listen endpoint (all interfaces) counts as open.
        let default = config(r#"{ mode: "router" }"#);
        assert!(matches!(check_zenoh(&default, false), Err(SecurityError::Insecure { .. })));
        // Loopback, TLS and a client that listens on nothing are fine.
        for ok in [
            r#"{ mode: "peer", listen: { endpoints: ["tcp/127.0.0.1:7447"] } }"#,
            r#"{ mode: "router", listen: { endpoints: ["tls/0.0.0.0:7447"] } }"#,
            r#"{ mode: "client", connect: { endpoints: ["tcp/10.0.0.5:7447"] } }"#,
            r#"{ mode: "router", listen: { endpoints: { router: ["tls/0.0.0.0:1"], peer: ["tcp/0.0.0.0:1"] } } }"#,
        ] {
            assert!(check_zenoh(&config(ok), false).is_ok(), "{ok}");
        }
    }

    #[test]
    fn a_mechanism_the_binary_lacks_is_an_error() {
        for (json, key) in [
            (r#"{ mode: "client", connect: { endpoints: ["quic/127.0.0.1:7447"] } }"#, "connect/endpoints"),
            (r#"{ mode: "peer", listen: { endpoints: ["udp/127.0.0.1:7447"] } }"#, "listen/endpoints"),
            (
                r#"{ mode: "client", transport: { auth: { pubkey: { public_key_file: "k.pem" } } } }"#,
                "transport/auth/pubkey/public_key_file",
            ),
            (
                r#"{ mode: "client", transport: { unicast: { compression: { enabled: true } } } }"#,
                "transport/unicast/compression/enabled",
            ),
            (r#"{ mode: "client", transport: { auth: { usrpwd: { user: "u" } } } }"#, "transport/auth/usrpwd"),
        ] {
            // Zenoh's own validation may refuse it first; either way it never runs.
            let Ok(parsed) = zenoh::Config::from_json5(json) else { continue };
            let e = check_zenoh(&parsed, true).unwrap_err();
            assert!(matches!(&e, SecurityError::Unsupported { key: k, .. } if k == key), "{json}: {e}");
        }
        let both = r#"{ mode: "client", transport: { auth: { usrpwd: { user: "u", password: "p" } } } }"#;
        assert!(check_zenoh(&config(both), false).is_ok());
    }

    #[test]
    fn names_must_be_chunks_and_distinct() {
        assert!(Roles::new("lab", vec!["cam1".into()], vec!["r1".into()]).is_ok());
        for bad in ["", "a/b", "@x", "predictor", "reader", "*"] {
            assert!(matches!(Roles::new("lab", vec![bad.into()], vec![]), Err(SecurityError::BadName { .. })), "{bad}");
        }
        assert!(matches!(Roles::new("lab", vec!["x".into()], vec!["x".into()]), Err(SecurityError::Duplicate { .. })));
        assert!(Roles::new("a/b", vec![], vec![]).is_err());
    }

    #[test]
    fn the_acl_denies_by_default_and_zenoh_accepts_it() {
        let roles = Roles::new("lab", vec!["cam1".into()], vec!["r1".into()]).unwrap();
        let acl = acl(&roles, false);
        assert_eq!(acl["default_permission"], "deny");
        let mut c = zenoh::Config::default();
        c.insert_json5("access_control", &acl.to_string()).unwrap();
        let text = acl.to_string();
        assert!(text.contains("foresight/lab/detections/cam1") && text.contains("foresight/lab/robots/r1/state"));
        // No identity may put a belief or a placement into the router, nor declare a queryable.
        for r in acl["rules"].as_array().unwrap() {
            let messages = r["messages"].as_array().unwrap();
            let ingress = r["flows"].as_array().unwrap().iter().any(|f| f == "ingress");
            assert!(!messages.iter().any(|m| m == "declare_queryable"), "{r}");
            for k in r["key_exprs"].as_array().unwrap() {
                let k = k.as_str().unwrap();
                let output = k.contains("/beliefs/") || k.ends_with("/placement");
                assert!(!(ingress && output && messages.iter().any(|m| m == "put")), "{r}");
            }
        }
        // With a separate router, the `predictor` identity alone gets its site's keys.
        let separate = super::acl(&roles, true);
        let mut c = zenoh::Config::default();
        c.insert_json5("access_control", &separate.to_string()).unwrap();
        let granted: Vec<&Value> = separate["policies"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|p| p["rules"].as_array().unwrap().iter().any(|r| r == "predictor_ingress"))
            .collect();
        assert_eq!(granted.len(), 1);
        assert_eq!(granted[0]["subjects"], json!(["predictor"]));
        let subject = separate["subjects"].as_array().unwrap().iter().find(|s| s["id"] == "predictor").unwrap();
        assert_eq!(subject["cert_common_names"], json!([PREDICTOR]));
    }
}

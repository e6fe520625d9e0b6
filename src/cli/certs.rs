//! `foresight certs --out DIR --site S --camera NAME... --robot NAME... [--listen E] [--router]`:
//! a development CA, a certificate per identity, the predictor's config, a Zenoh client
//! config per camera, robot and `reader`, and with `--router` a separate router's config
//! ([`foresight::certs::generate`]).

use foresight::certs::{self, CertsSpec};
use foresight::node::security::Roles;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The directory to write into (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// The site of the key expressions (`foresight/SITE/...`).
    #[arg(long, default_value = "demo")]
    pub site: String,
    /// Camera identities, each also its sensor id (one or more; repeatable).
    #[arg(long, num_args = 1..)]
    pub camera: Vec<String>,
    /// Robot identities, each also its robot id (one or more; repeatable).
    #[arg(long, num_args = 1..)]
    pub robot: Vec<String>,
    /// Where the predictor listens.
    #[arg(long, default_value = "tls/127.0.0.1:7447")]
    pub listen: String,
    /// Where the clients connect (default: the listen endpoint).
    #[arg(long)]
    pub connect: Option<String>,
    /// The scenario directory the predictor's config names.
    #[arg(long, default_value = "config/demo")]
    pub scenario: PathBuf,
    /// The interaction model the predictor's config names.
    #[arg(long, default_value = "config/interaction_model.csv")]
    pub model: PathBuf,
    /// Also write `router.json5` for a separate router (`zenohd -c router.json5`) that
    /// listens on `--listen` and holds the ACL; the predictors connect to it as clients
    /// (several may, with `[failover]`).
    #[arg(long)]
    pub router: bool,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let roles = Roles::new(&args.site, args.camera, args.robot)?;
    let spec = CertsSpec {
        out: args.out,
        roles,
        listen: args.listen,
        connect: args.connect,
        scenario_dir: args.scenario,
        model_file: args.model,
        separate_router: args.router,
    };
    let written = certs::generate(&spec)?;
    println!("CA            {}", written.ca.display());
    println!("predictor     {} (Zenoh: {})", written.config.display(), written.predictor_zenoh.display());
    if let Some(router) = &written.router {
        println!("router        {} (zenohd -c {})", router.display(), router.display());
    }
    for (name, path) in &written.clients {
        println!("{name:<13} {}", path.display());
    }
    println!("development certificates: for a deployment, use your own PKI (README, \"Security\")");
    Ok(())
}

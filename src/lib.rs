//! foresight: predicts human navigation goals (Bruckschen et al.) and places robots.
pub mod proto {
    //! Wire types generated from `proto/foresight/v1/*.proto`.
    include!(concat!(env!("OUT_DIR"), "/foresight.v1.rs"));
}

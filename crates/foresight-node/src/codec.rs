//! Protobuf over Zenoh: the wire crate's payload bytes as Zenoh payloads, with encoding
//! `application/protobuf;foresight.v1.NAME`.

pub use foresight_wire::{decode_bytes, decode_validated, DecodeError, Schema};
use zenoh::bytes::{Encoding, ZBytes};

/// `application/protobuf` with the message's full name as schema.
pub fn encoding<M: Schema>() -> Encoding {
    Encoding::APPLICATION_PROTOBUF.with_schema(M::NAME)
}

/// The protobuf bytes of a message, as a Zenoh payload.
pub fn encode<M: Schema>(message: &M) -> ZBytes {
    ZBytes::from(foresight_wire::encode(message))
}

/// Puts one message with its protobuf encoding (`application/protobuf;NAME`).
pub async fn put<M: Schema>(session: &zenoh::Session, key: &str, message: &M) -> zenoh::Result<()> {
    session.put(key, encode(message)).encoding(encoding::<M>()).await
}

/// Checks a sample's encoding against `expected`, a message's [`encoding`]: the default
/// (raw bytes), `application/protobuf` without a schema, or with that message's schema are
/// accepted; anything else is another message. `expected` is built once by the caller:
/// this runs for every input sample on Zenoh's receive thread, and building an encoding
/// with a schema allocates. The usual encodings are recognised by value; only an unusual
/// one is compared in its text form (what the rule is stated in).
pub(crate) fn check_encoding(encoding: &Encoding, expected: &Encoding) -> Result<(), DecodeError> {
    if encoding == expected || *encoding == Encoding::default() || *encoding == Encoding::APPLICATION_PROTOBUF {
        return Ok(());
    }
    let found = encoding.to_string();
    let plain = Encoding::APPLICATION_PROTOBUF.to_string();
    let named = expected.to_string();
    if found == plain || found == named {
        Ok(())
    } else {
        Err(DecodeError::WrongEncoding { found, expected: named })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use foresight_wire::proto;

    #[test]
    fn names_and_encodings() {
        assert_eq!(proto::GoalBelief::NAME, "foresight.v1.GoalBelief");
        assert_eq!(encoding::<proto::GoalBelief>().to_string(), "application/protobuf;foresight.v1.GoalBelief");
        assert!(check_encoding(&encoding::<proto::GoalBelief>(), &encoding::<proto::GoalBelief>()).is_ok());
        assert!(check_encoding(&Encoding::default(), &encoding::<proto::GoalBelief>()).is_ok());
        assert!(check_encoding(&Encoding::APPLICATION_PROTOBUF, &encoding::<proto::GoalBelief>()).is_ok());
        assert!(check_encoding(&encoding::<proto::Placement>(), &encoding::<proto::GoalBelief>()).is_err());
        assert!(check_encoding(&Encoding::TEXT_PLAIN, &encoding::<proto::GoalBelief>()).is_err());
    }
}

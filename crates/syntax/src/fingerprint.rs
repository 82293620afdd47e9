//! The model fingerprint: SHA-256 of the canonical IR text.
//!
//! It hashes the parsed model, not its tokens, because `proc_macro2` prints tokens
//! differently inside a macro and inside the xtask.

use crate::Model;
use sha2::{Digest, Sha256};

/// The fingerprint of `model`: the first 16 bytes of the SHA-256 of
/// [`Model::canonical_text`], in lowercase hex. Equal models, however formatted in the source,
/// have equal fingerprints; any change to a name, doc, energy or operating point changes it.
pub fn fingerprint(model: &Model) -> String {
    let digest = Sha256::digest(model.canonical_text().as_bytes());
    digest[..16].iter().map(|byte| format!("{byte:02x}")).collect()
}

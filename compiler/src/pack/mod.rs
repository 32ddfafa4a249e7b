//! Task packs: one self-contained file holding every variant of a compiled task, to deploy on a
//! robot without the sources (docs/packs.md).
//!
//! Layout (all integers little-endian):
//!
//! | offset | size | field |
//! | --- | --- | --- |
//! | 0 | 8 | magic `LOCOPACK` |
//! | 8 | 2 | format version ([`FORMAT_VERSION`]) |
//! | 10 | 2 | flags (0) |
//! | 12 | 8 | payload length in bytes |
//! | 20 | 32 | SHA-256 of the payload |
//! | 52 | … | payload: MessagePack (rmp-serde, structs as arrays) of the pack body |
//!
//! The body holds the compiler version, the SHA-256 of all sources (task files, URDF, SRDF:
//! path and content, sorted by path), the per-file hashes, and per variant the problem IR
//! (URDF text embedded) and its rules: the precomputed [`RuleTable`] when its bits fit in
//! [`TABLE_BUDGET_BYTES`], else only the [`RuleSet`], from which loading rebuilds the table;
//! and (format 2) its OCP data: the shared [`OcpProblem`] and the [`StructureTable`] of every
//! admitted (state, action) pair in every gait situation, deduplicated per end-effector phase
//! list; and (format 3) the plans section; (format 4) the planner's search grid in the IR: at most one plan per variant ([`plans`]). Loading re-validates the IR (robot rebuilt from its URDF text), checks the table
//! against the IR's rules ([`RuleTable::verify`]) and the OCP data against what the compiler
//! makes from the IR ([`StructureTable::verify`]), and the plans against the variants.
//!
//! Invariants: the same sources give byte-identical packs (no maps, no timestamps, fixed
//! orders); a pack that is truncated, corrupted (checksum), of a newer format or inconsistent
//! is refused with a [`PackError`]. The compiler does no IO: studio writes the bytes atomically.

pub mod plans;
mod summary;

pub use plans::StoredPlan;
pub use summary::{PackSummary, PlanSummary, VariantSummary};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::ir::{CompiledDocument, ProblemIr};
use crate::ocp::{OcpProblem, StructureTable};
use crate::rules::{RuleSet, RuleTable};

/// First bytes of every pack.
pub const MAGIC: [u8; 8] = *b"LOCOPACK";
/// The format this compiler writes and the newest it reads.
pub const FORMAT_VERSION: u16 = 4;
/// Header length in bytes.
pub const HEADER_LEN: usize = 52;
/// Largest rule-table bit array stored as such; larger tables are rebuilt on load.
pub const TABLE_BUDGET_BYTES: usize = 768 * 1024;
/// Largest structure table stored (plan indices: pairs × gait situations × end effectors);
/// above it the structures are made per mode from the stored [`OcpProblem`] when planning.
pub const STRUCTURE_BUDGET_ENTRIES: usize = 320 * 1024;
/// The compiler version written into packs.
pub const COMPILER_VERSION: &str = env!("CARGO_PKG_VERSION");

/// Why a pack cannot be built or read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PackError {
    /// Shorter than the header.
    #[error("not a task pack: {len} bytes, shorter than the {HEADER_LEN}-byte header")]
    TooShort {
        /// Bytes present.
        len: usize,
    },
    /// The magic bytes are wrong.
    #[error("not a task pack: the file does not start with `LOCOPACK`")]
    BadMagic,
    /// Written by a newer locoman.
    #[error(
        "pack format version {found} is newer than this locoman reads (up to {FORMAT_VERSION}); upgrade locoman"
    )]
    NewerFormat {
        /// The pack's version.
        found: u16,
    },
    /// Written by an older locoman in a format this one no longer reads.
    #[error(
        "pack format version {found} is older than this locoman reads ({FORMAT_VERSION}): {}; compile the task again",
        older_lacks(.found)
    )]
    OlderFormat {
        /// The pack's version.
        found: u16,
    },
    /// A version this locoman never wrote (0).
    #[error("pack format version {found} is not supported")]
    UnknownFormat {
        /// The pack's version.
        found: u16,
    },
    /// Unknown header flags.
    #[error("pack header has unknown flags {0:#06x}")]
    Flags(u16),
    /// The file is shorter than its header says.
    #[error("truncated pack: the header announces {expected} payload bytes, {got} are present")]
    Truncated {
        /// Announced.
        expected: u64,
        /// Present.
        got: u64,
    },
    /// Bytes after the payload.
    #[error("corrupted pack: {0} unexpected bytes after the payload")]
    TrailingBytes(u64),
    /// The payload does not match its checksum.
    #[error("corrupted pack: the payload's SHA-256 does not match the header")]
    Checksum,
    /// The payload does not decode, or decodes to an invalid problem.
    #[error("corrupted pack: {0}")]
    Decode(String),
    /// The rules stored for a variant disagree with its IR.
    #[error("inconsistent pack: variant {variant}: {reason}")]
    Inconsistent {
        /// The variant (`base` for the base task).
        variant: String,
        /// What disagrees.
        reason: String,
    },
    /// A variant's OCP data cannot be made (its planner settings give no whole grid).
    #[error("cannot pack: variant {variant}: {reason}")]
    Ocp {
        /// The variant.
        variant: String,
        /// Why.
        reason: String,
    },
    /// The document has errors, so some variant has no IR.
    #[error("cannot pack: variant {0} has errors")]
    HasErrors(String),
    /// A plan names a variant the pack does not hold.
    #[error("the pack has no variant {0} to store a plan for")]
    UnknownVariant(String),
    /// The variant has a plan already and replacing it was not asked for.
    #[error("the pack holds a plan for {0} already (replace it with --force)")]
    PlanExists(String),
}

/// What an older format lacks, for its refusal.
fn older_lacks(found: &u16) -> &'static str {
    match found {
        1 => "it has no OCP structures and no plans section",
        2 => "it has no plans section",
        _ => "its planner settings lack the search grid (`search_time_step`)",
    }
}

/// One source file: path as loaded and SHA-256 of its bytes (hex).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SourceEntry {
    /// Path as given to the loader.
    pub path: String,
    /// Lower-case hex SHA-256.
    pub sha256: String,
}

/// How a variant's rules are stored.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
enum StoredRules {
    Table(RuleTable),
    Set(RuleSet),
}

#[derive(Serialize, Deserialize)]
struct StoredVariant {
    ir: ProblemIr,
    rules: StoredRules,
    ocp: OcpProblem,
    structures: Option<StructureTable>,
}

#[derive(Serialize, Deserialize)]
struct Body {
    compiler_version: String,
    source_hash: String,
    sources: Vec<SourceEntry>,
    variants: Vec<StoredVariant>,
    /// Format 3.
    plans: Vec<StoredPlan>,
}

/// One variant of a pack: its IR and its (verified) rule table.
#[derive(Clone, Debug, PartialEq)]
pub struct PackVariant {
    /// The problem.
    pub ir: ProblemIr,
    /// The rule table for `ir.rules()`.
    pub table: RuleTable,
    /// Whether the pack stores the table's bits (else the table was rebuilt on load).
    pub table_stored: bool,
    /// The OCP data shared by the variant's modes.
    pub ocp: OcpProblem,
    /// The OCP structure of every admitted pair; `None` when the table would exceed
    /// [`STRUCTURE_BUDGET_ENTRIES`] (the structures are then made per mode from `ocp`).
    pub structures: Option<StructureTable>,
}

/// A loaded or freshly built pack.
#[derive(Clone, Debug, PartialEq)]
pub struct Pack {
    /// Version of the compiler that wrote it.
    pub compiler_version: String,
    /// SHA-256 over all sources (hex).
    pub source_hash: String,
    /// Per-file hashes, sorted by path.
    pub sources: Vec<SourceEntry>,
    /// Base task first, then the variants in definition order.
    pub variants: Vec<PackVariant>,
    /// At most one plan per variant, in variant order ([`Pack::set_plan`]).
    pub plans: Vec<StoredPlan>,
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The display name of a variant (`base` for the base task).
pub fn variant_label(name: Option<&str>) -> String {
    name.map_or_else(|| "base".to_owned(), |n| format!("`{n}`"))
}

impl Pack {
    /// Builds a pack from a compiled document and the task files it was loaded from
    /// (`(path, bytes)`; the URDF and SRDF come from the IR). Fails if any variant has errors.
    pub fn build(
        compiled: &CompiledDocument,
        task_files: &[(String, Vec<u8>)],
    ) -> Result<Pack, PackError> {
        let mut variants = Vec::new();
        let mut files: Vec<(String, Vec<u8>)> = task_files.to_vec();
        for v in &compiled.variants {
            let ir =
                v.ir.as_ref()
                    .ok_or_else(|| PackError::HasErrors(variant_label(v.variant.as_deref())))?;
            robot_files(ir, &mut files);
            let table = RuleTable::build(ir.rules().clone());
            let table_stored = table.bits().len() * 8 <= TABLE_BUDGET_BYTES;
            let ocp = OcpProblem::new(ir).map_err(|e| PackError::Ocp {
                variant: variant_label(v.variant.as_deref()),
                reason: e.to_string(),
            })?;
            let situations = ocp.modes.gait.segment_starts(ocp.grid().intervals).len();
            let entries =
                table.admitted_pairs() as usize * situations * ir.data().n_end_effectors();
            let structures =
                (entries <= STRUCTURE_BUDGET_ENTRIES).then(|| StructureTable::build(&ocp, &table));
            variants.push(PackVariant {
                ir: ir.clone(),
                table,
                table_stored,
                ocp,
                structures,
            });
        }
        let (source_hash, sources) = source_hashes(files);
        Ok(Pack {
            compiler_version: COMPILER_VERSION.to_owned(),
            source_hash,
            sources,
            variants,
            plans: Vec::new(),
        })
    }

    /// The source hash and per-file hashes a pack of `compiled` (loaded from `task_files`)
    /// would carry, without building its tables: what `locoman plan --pack` compares to tell
    /// whether a pack was compiled from these sources.
    pub fn source_hash_of(
        compiled: &CompiledDocument,
        task_files: &[(String, Vec<u8>)],
    ) -> Result<(String, Vec<SourceEntry>), PackError> {
        let mut files: Vec<(String, Vec<u8>)> = task_files.to_vec();
        for v in &compiled.variants {
            let ir =
                v.ir.as_ref()
                    .ok_or_else(|| PackError::HasErrors(variant_label(v.variant.as_deref())))?;
            robot_files(ir, &mut files);
        }
        Ok(source_hashes(files))
    }

    /// The variant called `name` (`None`: the base task).
    pub fn variant(&self, name: Option<&str>) -> Option<&PackVariant> {
        self.variants
            .iter()
            .find(|v| v.ir.data().variant.as_deref() == name)
    }

    /// The pack's bytes (header + payload); deterministic.
    pub fn to_bytes(&self) -> Vec<u8> {
        let body = Body {
            compiler_version: self.compiler_version.clone(),
            source_hash: self.source_hash.clone(),
            sources: self.sources.clone(),
            variants: self.variants.iter().map(stored).collect(),
            plans: self.plans.clone(),
        };
        let payload = rmp_serde::to_vec(&body).expect("pack bodies serialise");
        let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
        out.extend_from_slice(&MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&0u16.to_le_bytes());
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&Sha256::digest(&payload));
        out.extend_from_slice(&payload);
        out
    }

    /// Reads and validates a pack.
    pub fn from_bytes(bytes: &[u8]) -> Result<Pack, PackError> {
        let payload = check_header(bytes)?;
        let body: Body =
            rmp_serde::from_slice(payload).map_err(|e| PackError::Decode(e.to_string()))?;
        let variants = body
            .variants
            .into_iter()
            .map(loaded)
            .collect::<Result<Vec<_>, _>>()?;
        let pack = Pack {
            compiler_version: body.compiler_version,
            source_hash: body.source_hash,
            sources: body.sources,
            variants,
            plans: body.plans,
        };
        pack.check_plans()?;
        Ok(pack)
    }

    /// Encoded size of one variant's IR, rules and OCP data, in bytes (the 1 MB budget's
    /// measure).
    pub fn variant_size(v: &PackVariant) -> usize {
        rmp_serde::to_vec(&stored(v)).map_or(0, |b| b.len())
    }
}

/// The robot's URDF and SRDF as source files of a pack.
fn robot_files(ir: &ProblemIr, files: &mut Vec<(String, Vec<u8>)>) {
    let r = &ir.data().robot;
    files.push((r.urdf_path.clone(), r.urdf_text.as_bytes().to_vec()));
    if let Some(s) = &r.srdf_text {
        files.push((format!("{} (SRDF)", r.urdf_path), s.as_bytes().to_vec()));
    }
}

/// The hash over all files (path and bytes, sorted by path, repeats dropped) and each file's.
fn source_hashes(mut files: Vec<(String, Vec<u8>)>) -> (String, Vec<SourceEntry>) {
    files.sort();
    files.dedup();
    let mut all = Sha256::new();
    let mut sources = Vec::new();
    for (path, bytes) in &files {
        all.update((path.len() as u64).to_le_bytes());
        all.update(path.as_bytes());
        all.update((bytes.len() as u64).to_le_bytes());
        all.update(bytes);
        sources.push(SourceEntry {
            path: path.clone(),
            sha256: hex(&Sha256::digest(bytes)),
        });
    }
    (hex(&all.finalize()), sources)
}

fn stored(v: &PackVariant) -> StoredVariant {
    let rules = if v.table_stored {
        StoredRules::Table(v.table.clone())
    } else {
        StoredRules::Set(v.table.rules().clone())
    };
    StoredVariant {
        ir: v.ir.clone(),
        rules,
        ocp: v.ocp.clone(),
        structures: v.structures.clone(),
    }
}

fn loaded(v: StoredVariant) -> Result<PackVariant, PackError> {
    let label = variant_label(v.ir.data().variant.as_deref());
    let bad = |reason: String| PackError::Inconsistent {
        variant: label.clone(),
        reason,
    };
    let (table, table_stored) = match v.rules {
        StoredRules::Table(t) => {
            t.verify().map_err(|e| bad(e.to_string()))?;
            (t, true)
        }
        StoredRules::Set(s) => (RuleTable::build(s), false),
    };
    if table.rules() != v.ir.rules() {
        return Err(bad("the stored rules are not the IR's rules".into()));
    }
    let ocp = OcpProblem::new(&v.ir).map_err(|e| bad(e.to_string()))?;
    if ocp != v.ocp {
        return Err(bad(
            "the stored OCP data is not what the IR compiles to".into()
        ));
    }
    if let Some(s) = &v.structures {
        s.verify(&ocp, &table).map_err(bad)?;
    }
    Ok(PackVariant {
        ir: v.ir,
        table,
        table_stored,
        ocp,
        structures: v.structures,
    })
}

/// Checks magic, version, flags, length and checksum; returns the payload.
fn check_header(bytes: &[u8]) -> Result<&[u8], PackError> {
    if bytes.len() < HEADER_LEN {
        if bytes.len() >= MAGIC.len() && bytes[..MAGIC.len()] != MAGIC {
            return Err(PackError::BadMagic);
        }
        return Err(PackError::TooShort { len: bytes.len() });
    }
    if bytes[..8] != MAGIC {
        return Err(PackError::BadMagic);
    }
    let version = u16::from_le_bytes([bytes[8], bytes[9]]);
    if version > FORMAT_VERSION {
        return Err(PackError::NewerFormat { found: version });
    }
    if version == 0 {
        return Err(PackError::UnknownFormat { found: version });
    }
    if version < FORMAT_VERSION {
        return Err(PackError::OlderFormat { found: version });
    }
    let flags = u16::from_le_bytes([bytes[10], bytes[11]]);
    if flags != 0 {
        return Err(PackError::Flags(flags));
    }
    let len = u64::from_le_bytes(bytes[12..20].try_into().expect("8 bytes"));
    let got = (bytes.len() - HEADER_LEN) as u64;
    if got < len {
        return Err(PackError::Truncated { expected: len, got });
    }
    if got > len {
        return Err(PackError::TrailingBytes(got - len));
    }
    let payload = &bytes[HEADER_LEN..];
    if Sha256::digest(payload).as_slice() != &bytes[20..52] {
        return Err(PackError::Checksum);
    }
    Ok(payload)
}

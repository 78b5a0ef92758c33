//! The Karel language: what a program is, what it does, and how the synthesis engine sees it.
//!
//! This part is the domain the thesis synthesizes in. A program has three forms, each for one
//! reader: the typed tree ([`ast`]) that people and the parser ([`syntax`]) write, the
//! derivation tree of a grammar ([`grammar`]) that the engine enumerates, and flat code
//! ([`code`]) that the interpreter ([`interp`]) runs. The engine never builds a tree for a
//! candidate: [`compose`] appends its code from its children's already-compiled parts, and
//! [`signature`] composes what a part does on every state of the demonstrated traces from its
//! children's, so a candidate's fit is known without running it. [`domain`] ties these
//! together as the engine's [`tracesynth_engine::Domain`].
//!
//! What running means is a value ([`semantics`]), since the implementations in the field
//! disagree on failures, the bag and loop limits; [`guard`] is the WHILE guard one of them
//! needs. The world ([`world`], its ASCII format in [`ascii`]) is the state a trace records.
//!
//! Dependencies point inward: this part uses no other part of the crate. The benchmark
//! ([`crate::benchmark`]) draws and scores problems in this language and the RL part
//! ([`crate::rl`]) runs its programs as policies.

pub(crate) mod ascii;
pub(crate) mod ast;
pub(crate) mod code;
pub(crate) mod compose;
pub(crate) mod domain;
pub(crate) mod error;
pub(crate) mod grammar;
pub(crate) mod guard;
pub(crate) mod interp;
pub(crate) mod rules;
pub(crate) mod semantics;
pub(crate) mod signature;
pub(crate) mod syntax;
pub(crate) mod world;

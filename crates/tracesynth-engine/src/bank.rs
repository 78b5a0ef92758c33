//! The bank's compiled side: every program the enumerator admits, compiled at once from its
//! children's parts, and the equivalence that keeps some out.

use crate::domain::{Domain, Problem};
use crate::enumerate::Admit;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;
use std::hash::{BuildHasherDefault, Hasher};
use tracesynth_grammar::{NonterminalId, RuleId};

/// Observational equivalence: which candidates and subprograms are discarded because they
/// behave like an earlier one.
///
/// With [`Equivalence::Observational`]:
/// - a **candidate** whose results on all examples (outcome, every state of its trace and its
///   final state) equal an earlier candidate's is discarded: it counts as enumerated and as
///   equivalent, and Probe does not learn from it again;
/// - a **subprogram** is left out of the bank when, from every *context* (each example's input
///   and every demonstrated state), it does what an earlier, no dearer subprogram of the same
///   stream does ([`Domain::observe`]).
///
/// In the `exact` match mode with whole traces, every subprogram of a solution starts from a
/// demonstrated state (the thesis' traces record every change of state), so the pruning loses
/// no solution, only dearer copies; it can lose one when the domain's run limits bind (two
/// subprograms that behave alike may use up different amounts of a work limit), with `output`
/// matching, or with a cap on the states used, where a solution may pass through undemonstrated
/// states. Results are compared by 64-bit hashes, so a hash collision (about one in 2^64 per
/// pair) could discard a distinct program. The thesis' own code had none of this, so it is off
/// in the thesis' rows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Equivalence {
    /// Every program is kept (the thesis).
    #[default]
    Off,
    /// Candidates and subprograms equivalent on the examples are discarded.
    Observational,
}

/// The states a subprogram can start from in a solution: every input and demonstrated state,
/// each once.
pub(crate) fn contexts<S: PartialEq>(problem: &Problem<S>) -> Vec<&S> {
    let mut out: Vec<&S> = Vec::new();
    for example in &problem.examples {
        for state in std::iter::once(&example.input).chain(&example.trace) {
            if !out.contains(&state) {
                out.push(state);
            }
        }
    }
    out
}

/// A hasher for keys that are already hashes.
#[derive(Default)]
pub(crate) struct Prehashed(u64);

impl Hasher for Prehashed {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 << 8) ^ u64::from(b);
        }
    }
    fn write_u64(&mut self, h: u64) {
        self.0 = h;
    }
}

/// Result hashes seen.
pub(crate) type Seen = HashSet<u64, BuildHasherDefault<Prehashed>>;

/// A fast non-cryptographic hasher (FxHash's multiply-rotate) for observed results.
#[derive(Default)]
pub(crate) struct ResultHasher(u64);

impl Hasher for ResultHasher {
    fn finish(&self) -> u64 {
        // A final avalanche, so that nearby inputs spread over the table.
        let mut h = self.0;
        h ^= h >> 33;
        h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^ (h >> 33)
    }
    fn write(&mut self, bytes: &[u8]) {
        let mut chunks = bytes.chunks_exact(8);
        for c in &mut chunks {
            self.mix(u64::from_le_bytes(c.try_into().expect("8 bytes")));
        }
        for &b in chunks.remainder() {
            self.mix(u64::from(b));
        }
    }
    fn write_u8(&mut self, i: u8) {
        self.mix(u64::from(i));
    }
    fn write_u32(&mut self, i: u32) {
        self.mix(u64::from(i));
    }
    fn write_u64(&mut self, i: u64) {
        self.mix(i);
    }
    fn write_usize(&mut self, i: usize) {
        self.mix(i as u64);
    }
}

impl ResultHasher {
    #[inline]
    pub(crate) fn mix(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

/// The contexts subprograms are observed from, and the results seen per stream
/// (`seen[offset][nonterminal]`).
struct Observed<'p, S> {
    contexts: &'p [&'p S],
    seen: Vec<Vec<Seen>>,
}

/// The bank's compiled side: every admitted program's part, aligned with the enumerator's
/// streams, and the equivalence sets of subprograms.
pub(crate) struct Bank<'p, D: Domain> {
    pub(crate) domain: &'p D,
    pub(crate) arena: D::Arena,
    /// `parts[offset][nonterminal][item]`.
    pub(crate) parts: Vec<Vec<Vec<D::Part>>>,
    children: Vec<D::Part>,
    /// With observational equivalence: the contexts and each stream's results seen.
    equivalence: Option<Observed<'p, D::State>>,
    /// `N` when the start symbol's only rule is `Start = N`.
    wrapped: Option<NonterminalId>,
    pub(crate) pruned: u64,
}

impl<'p, D: Domain> Bank<'p, D> {
    pub(crate) fn new(
        domain: &'p D,
        contexts: &'p [&'p D::State],
        equivalence: Equivalence,
        max_depth: usize,
    ) -> Bank<'p, D> {
        let per_offset = |_| vec![Default::default(); domain.grammar().nonterminals().len()];
        Bank {
            domain,
            arena: D::Arena::default(),
            parts: (0..max_depth).map(per_offset).collect(),
            children: Vec::new(),
            equivalence: (equivalence == Equivalence::Observational).then(|| {
                let sets = (0..max_depth)
                    .map(|_| {
                        (0..domain.grammar().nonterminals().len())
                            .map(|_| Seen::default())
                            .collect()
                    })
                    .collect();
                Observed {
                    contexts,
                    seen: sets,
                }
            }),
            wrapped: match domain.grammar().rules_for(domain.grammar().start()) {
                &[only] => match domain.grammar().rule(only).children[..] {
                    [n] => Some(n),
                    _ => None,
                },
                _ => None,
            },
            pruned: 0,
        }
    }
}

impl<D: Domain> Admit for Bank<'_, D> {
    fn admit(&mut self, lhs: NonterminalId, offset: usize, rule: RuleId, children: &[u32]) -> bool {
        let rhs = &self.domain.grammar().rule(rule).children;
        self.children.clear();
        for (nt, &i) in rhs.iter().zip(children) {
            self.children
                .push(self.parts[offset + 1][nt.0 as usize][i as usize]);
        }
        let Some(part) = self.domain.compose(&mut self.arena, rule, &self.children) else {
            return false;
        };
        // Whole candidates are compared by their results (offset 0), and so is the child of
        // a start rule that only wraps one nonterminal: it runs as the whole program.
        let whole = offset == 0 || (offset == 1 && self.wrapped == Some(lhs));
        if let Some(observed) = self.equivalence.as_mut().filter(|_| !whole) {
            let mut hasher = ResultHasher::default();
            if self
                .domain
                .observe(&self.arena, part, observed.contexts, &mut hasher)
                && !observed.seen[offset][lhs.0 as usize].insert(hasher.finish())
            {
                self.pruned += 1;
                return false;
            }
        }
        self.parts[offset][lhs.0 as usize].push(part);
        true
    }
}

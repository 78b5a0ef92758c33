//! The bank's compiled side: every program the enumerator admits, compiled at once from its
//! children's parts, and the equivalence that keeps some out.

use crate::domain::{Domain, MeaningRequest};
use crate::enumerate::Admit;
use crate::hash::{Prehashed, ResultHasher, Seen};
use crate::limits::Limits;
use crate::signature::{Contexts, Step, TraceSupport};
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use std::time::Instant;
use tracesynth_grammar::{NonterminalId, RuleId};

/// What the bank compares subprograms by, as the search sets it up.
pub(crate) enum Keeping<'p, S> {
    /// Nothing: every program is kept.
    All,
    /// Results from every context ([`Equivalence::Observational`](crate::Equivalence::Observational)).
    Observed(&'p [&'p S]),
    /// Trace signatures ([`Equivalence::Trace`](crate::Equivalence::Trace)).
    Traced(&'p Contexts<'p, S>, TraceSupport),
}

/// Observational equivalence: the contexts subprograms are observed from, and the results
/// seen per stream (`seen[offset][nonterminal]`).
struct Observed<'p, S> {
    contexts: &'p [&'p S],
    seen: Vec<Vec<Seen>>,
}

/// The most children a rule can have for its program to get a trace signature.
const MAX_ARITY: usize = 4;

/// The most steps the bank holds, about 800 MB: the bound on its signatures' memory.
pub(crate) const MAX_STEPS: usize = 1 << 26;

/// An item without a signature.
const UNSIGNED: u32 = u32::MAX;

/// Trace signatures of the bank's programs ([`crate::signature`]).
struct Traced<'p, S> {
    contexts: &'p Contexts<'p, S>,
    /// Every context in order: where a subprogram's signature is taken.
    all: Vec<u32>,
    /// Each example's first context: where a whole program's is taken.
    starts: Vec<u32>,
    /// Signatures of subprograms, `contexts.len()` steps each, and of whole programs, one
    /// step per example each.
    pool: Vec<Step>,
    /// `signed[offset][nonterminal][item]`: where the item's signature starts in `pool`.
    signed: Vec<Vec<Vec<u32>>>,
    /// `kept[offset][nonterminal]`: the kept signatures by the hash of their positions.
    kept: Vec<Vec<Kept>>,
    work_limit: Option<u64>,
}

/// Kept signatures by the hash of their positions: the hashes alone when work is not
/// tracked, else with their places in the pool, to compare work.
enum Kept {
    Hashes(Seen),
    Places(HashMap<u64, Vec<u32>, BuildHasherDefault<Prehashed>>),
}

/// How the bank keeps programs out.
enum Keep<'p, S> {
    All,
    Observed(Observed<'p, S>),
    Traced(Box<Traced<'p, S>>),
}

/// One empty set per stream.
fn sets(max_depth: usize, nonterminals: usize) -> Vec<Vec<Seen>> {
    (0..max_depth)
        .map(|_| (0..nonterminals).map(|_| Seen::default()).collect())
        .collect()
}

/// The bank's compiled side: every admitted program's part, aligned with the enumerator's
/// streams, and the equivalence sets of subprograms.
pub(crate) struct Bank<'p, D: Domain> {
    pub(crate) domain: &'p D,
    pub(crate) arena: D::Arena,
    /// `parts[offset][nonterminal][item]`.
    pub(crate) parts: Vec<Vec<Vec<D::Part>>>,
    children: Vec<D::Part>,
    keep: Keep<'p, D::State>,
    /// `N` when the start symbol's only rule is `Start = N`.
    wrapped: Option<NonterminalId>,
    pub(crate) pruned: u64,
    /// Subprograms offered so far, and the most it may be offered.
    tried: u64,
    max_tried: u64,
    /// When the search's time limit passes.
    deadline: Option<Instant>,
    /// The limit that stopped the bank, if one did.
    pub(crate) halt: Option<Halt>,
}

/// Why a bank stopped enumerating before its space was exhausted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Halt {
    /// The search's time limit passed while the bank looked for its next program.
    Time,
    /// It was offered [`SUBPROGRAMS_PER_CANDIDATE`] times the budget of subprograms.
    Tried(u64),
    /// Its signatures reached [`MAX_STEPS`].
    Memory,
}

/// The bound on the subprograms a bank may be offered, per candidate of the budget: it keeps a
/// search whose streams find no new behaviour (every new subprogram is equivalent to a kept
/// one) from running without end between two candidates.
pub(crate) const SUBPROGRAMS_PER_CANDIDATE: u64 = 256;

impl<'p, D: Domain> Bank<'p, D> {
    pub(crate) fn new(
        domain: &'p D,
        keeping: &Keeping<'p, D::State>,
        limits: &Limits,
        started: Instant,
    ) -> Bank<'p, D> {
        let max_depth = limits.max_depth;
        let nonterminals = domain.grammar().nonterminals().len();
        let streams = |_| vec![Vec::new(); nonterminals];
        let keep = match *keeping {
            Keeping::All => Keep::All,
            Keeping::Observed(contexts) => Keep::Observed(Observed {
                contexts,
                seen: sets(max_depth, nonterminals),
            }),
            Keeping::Traced(contexts, support) => Keep::Traced(Box::new(Traced {
                contexts,
                all: (0..contexts.len() as u32).collect(),
                starts: contexts.bounds().iter().map(|b| b.0).collect(),
                pool: Vec::new(),
                signed: (0..max_depth).map(streams).collect(),
                kept: (0..max_depth)
                    .map(|_| {
                        (0..nonterminals)
                            .map(|_| match support.work_limit {
                                None => Kept::Hashes(Seen::default()),
                                Some(_) => Kept::Places(HashMap::default()),
                            })
                            .collect()
                    })
                    .collect(),
                work_limit: support.work_limit,
            })),
        };
        Bank {
            domain,
            arena: D::Arena::default(),
            parts: (0..max_depth)
                .map(|_| vec![Vec::new(); nonterminals])
                .collect(),
            children: Vec::new(),
            keep,
            wrapped: match domain.grammar().rules_for(domain.grammar().start()) {
                &[only] => match domain.grammar().rule(only).children[..] {
                    [n] => Some(n),
                    _ => None,
                },
                _ => None,
            },
            pruned: 0,
            tried: 0,
            max_tried: limits.budget.saturating_mul(SUBPROGRAMS_PER_CANDIDATE),
            deadline: limits.time_limit.and_then(|t| started.checked_add(t)),
            halt: None,
        }
    }

    /// The trace signature of whole program `index` from each example's input, when it has one.
    pub(crate) fn whole_signature(&self, index: usize) -> Option<&[Step]> {
        let Keep::Traced(t) = &self.keep else {
            return None;
        };
        let at = t.signed[0][self.domain.grammar().start().0 as usize][index];
        (at != UNSIGNED).then(|| &t.pool[at as usize..at as usize + t.starts.len()])
    }

    /// Whether `lhs` at `offset` holds whole programs: the start symbol, or what it only wraps.
    fn whole(&self, lhs: NonterminalId, offset: usize) -> bool {
        offset == 0 || (offset == 1 && self.wrapped == Some(lhs))
    }
}

impl<D: Domain> Admit for Bank<'_, D> {
    fn halted(&self) -> bool {
        self.halt.is_some()
    }

    fn admit(&mut self, lhs: NonterminalId, offset: usize, rule: RuleId, children: &[u32]) -> bool {
        self.tried += 1;
        if self.tried > self.max_tried {
            self.halt = Some(Halt::Tried(self.max_tried));
            return false;
        }
        if self.tried.is_multiple_of(1024) && self.deadline.is_some_and(|d| Instant::now() >= d) {
            self.halt = Some(Halt::Time);
            return false;
        }
        let rhs = &self.domain.grammar().rule(rule).children;
        self.children.clear();
        for (nt, &i) in rhs.iter().zip(children) {
            self.children
                .push(self.parts[offset + 1][nt.0 as usize][i as usize]);
        }
        let Some(part) = self.domain.compose(&mut self.arena, rule, &self.children) else {
            return false;
        };
        let whole = self.whole(lhs, offset);
        let kept = match &mut self.keep {
            Keep::All => true,
            // Whole candidates are compared by their results on the examples, in the search
            // loop (which does not count a repeated one as a step).
            Keep::Observed(_) if whole => true,
            Keep::Observed(observed) => {
                let mut hasher = ResultHasher::default();
                let compared =
                    self.domain
                        .observe(&self.arena, part, observed.contexts, &mut hasher);
                !compared || observed.seen[offset][lhs.0 as usize].insert(hasher.finish())
            }
            Keep::Traced(traced) => {
                let wraps = offset == 0 && self.wrapped.is_some();
                match sign(
                    self.domain,
                    &self.arena,
                    traced,
                    (lhs, offset, rule),
                    children,
                    part,
                    whole,
                    wraps,
                ) {
                    Signed::Kept => true,
                    Signed::Equivalent => false,
                    Signed::Full => {
                        self.halt = Some(Halt::Memory);
                        return false;
                    }
                }
            }
        };
        if !kept {
            self.pruned += 1;
            return false;
        }
        self.parts[offset][lhs.0 as usize].push(part);
        true
    }
}

/// What became of a subprogram offered to a traced bank.
enum Signed {
    Kept,
    Equivalent,
    Full,
}

/// Takes the trace signature of a program just made by `rule` over `children` (item indices
/// of the next offset), from every context, or from the inputs for a whole program; keeps a
/// subprogram unless an earlier one of the same stream has the same signature. A start rule
/// that only wraps a whole program has its signature. Whole candidates are all kept and
/// left to the search loop to compare, so that those equivalent to an earlier one are
/// counted as candidates (and against the budget).
#[allow(clippy::too_many_arguments)]
fn sign<D: Domain>(
    domain: &D,
    arena: &D::Arena,
    t: &mut Traced<'_, D::State>,
    (lhs, offset, rule): (NonterminalId, usize, RuleId),
    children: &[u32],
    part: D::Part,
    whole: bool,
    wraps: bool,
) -> Signed {
    let rhs = &domain.grammar().rule(rule).children;
    let at = if whole { &t.starts } else { &t.all };
    // The signature is written in place at the pool's end, and dropped again if not kept.
    let base = t.pool.len();
    if base + at.len() > MAX_STEPS {
        return Signed::Full;
    }
    t.pool.resize(base + at.len(), Step::default());
    let (pool, out) = t.pool.split_at_mut(base);
    let signed = if wraps {
        // The child is a whole program: its signature from the inputs is this one's.
        let from = t.signed[1][rhs[0].0 as usize][children[0] as usize] as usize;
        if from != UNSIGNED as usize {
            out.copy_from_slice(&pool[from..from + out.len()]);
        }
        from != UNSIGNED as usize
    } else if rhs.len() <= MAX_ARITY {
        let mut kids: [Option<&[Step]>; MAX_ARITY] = [None; MAX_ARITY];
        let width = t.all.len();
        for (k, (nt, &i)) in rhs.iter().zip(children).enumerate() {
            let from = t.signed[offset + 1][nt.0 as usize][i as usize] as usize;
            kids[k] = (from != UNSIGNED as usize).then(|| &pool[from..from + width]);
        }
        let kids = &kids[..rhs.len()];
        let track_work = t.work_limit.is_some();
        let ask = MeaningRequest {
            arena,
            rule,
            part,
            children: kids,
            contexts: t.contexts,
            at,
            track_work,
        };
        domain.meaning(&ask, out)
    } else {
        false
    };
    if !signed {
        t.pool.truncate(base);
        t.signed[offset][lhs.0 as usize].push(UNSIGNED);
        return Signed::Kept;
    }
    if let Some(limit) = t.work_limit {
        // Work that exceeds the limit even from a count of 0 never completes.
        for step in out.iter_mut() {
            if !step.is_failed() && !step.work.fits(limit) {
                *step = Step::failed(step.position());
            }
        }
    }
    if !whole {
        let stream = &mut t.kept[offset][lhs.0 as usize];
        if dominated(pool, out, stream) {
            t.pool.truncate(base);
            return Signed::Equivalent;
        }
    }
    t.signed[offset][lhs.0 as usize].push(base as u32);
    Signed::Kept
}

/// The hash of a signature's positions. A hash is a chain of multiplications, so it takes two
/// positions a word and four independent chains (one per word of every four), combined at
/// the end: a quarter as long a chain as one position a word.
fn positions_hash(steps: &[Step]) -> u64 {
    let word = |pair: &[Step]| {
        let second = pair.get(1).map_or(u32::MAX, |s| s.key());
        u64::from(pair[0].key()) << 32 | u64::from(second)
    };
    let mut lanes: [ResultHasher; 4] = Default::default();
    let mut quads = steps.chunks_exact(8);
    for quad in &mut quads {
        for (lane, pair) in lanes.iter_mut().zip(quad.chunks_exact(2)) {
            lane.mix(word(pair));
        }
    }
    for pair in quads.remainder().chunks(2) {
        lanes[0].mix(word(pair));
    }
    let mut hasher = ResultHasher::default();
    for lane in &lanes {
        hasher.mix(lane.finish());
    }
    hasher.mix(steps.len() as u64);
    hasher.finish()
}

/// Whether signature `new` is another's of the stream whose kept signatures are `kept` (by
/// the hash of their positions, places in `pool`): the same positions everywhere and, when
/// work is tracked, at least as much work everywhere (a kept program that returns at the same
/// places having counted and needed no more can stand in for it anywhere the budget
/// allows). If not, it is recorded as kept, at the end of `pool`.
fn dominated(pool: &[Step], new: &[Step], kept: &mut Kept) -> bool {
    let key = positions_hash(new);
    let places = match kept {
        // Without work, equal positions are the whole signature: the hash decides, as for
        // observational equivalence.
        Kept::Hashes(seen) => return !seen.insert(key),
        Kept::Places(places) => places,
    };
    let bucket = places.entry(key).or_default();
    let stands_in = bucket.iter().any(|&at| {
        let other = &pool[at as usize..at as usize + new.len()];
        other.iter().zip(new).all(|(o, n)| {
            o.key() == n.key() && o.work.done <= n.work.done && o.work.need <= n.work.need
        })
    });
    if !stands_in {
        bucket.push(pool.len() as u32);
    }
    stands_in
}

//! What the engine knows of a domain: the [`Domain`] trait (the problems it is given are
//! [`Problem`]s, re-exported here).

pub use crate::problem::{Example, MatchMode, Problem};
use crate::signature::{Contexts, Step, TraceSupport};
use std::hash::{Hash, Hasher};
use tracesynth_grammar::{Grammar, NonterminalId, Program, RuleId};

/// A domain the engine can search.
///
/// The engine never builds candidate trees: each program the bank admits is compiled at once
/// from its children's compiled [`Part`](Domain::Part)s ([`Domain::compose`]), so a sequence
/// reuses its parts' code, and whole programs are run from their parts ([`Domain::run`]).
pub trait Domain {
    /// A world state: what examples and traces are made of.
    type State: PartialEq + Hash;

    /// A compiled subprogram as the bank keeps it: a small handle, typically a range of the
    /// arena.
    type Part: Copy;

    /// Where compiled parts live (for example one code buffer); each bank starts a fresh one.
    type Arena: Default;

    /// The grammar whose programs the engine enumerates.
    fn grammar(&self) -> &Grammar;

    /// Compiles `rule` over its children's parts (in the rule's child order) into `arena`, or
    /// `None` when the result is not a program of the domain (it then joins no stream).
    fn compose(
        &self,
        arena: &mut Self::Arena,
        rule: RuleId,
        children: &[Self::Part],
    ) -> Option<Self::Part>;

    /// Runs a whole program from `input`, calling `step` with the state after every change
    /// (the thesis' trace without its initial state), so that the final state is the last one
    /// passed to `step`, or `input` when there was none. Returns whether the program ran to
    /// its end (`false` for a crash or a limit, as the domain defines them). Nothing is
    /// returned by value, so a domain can run in a reused buffer without allocating.
    fn run(
        &self,
        arena: &Self::Arena,
        program: Self::Part,
        input: &Self::State,
        step: &mut dyn FnMut(&Self::State),
    ) -> bool;

    /// Feeds `hasher` what tells `state`, reached by one step of a run, apart from any other
    /// state a run from the same start can reach by one step from the same previous state.
    /// Observational equivalence hashes every step of a run this way. The default hashes the
    /// whole state; a domain whose steps change little can hash only what a step can change.
    fn fingerprint(&self, state: &Self::State, hasher: &mut dyn Hasher) {
        state.hash(&mut &mut *hasher);
    }

    /// Whether programs of nonterminal `nt` run on their own. The thesis' beam yields the
    /// programs of every shape it keeps, of any type; those of a type that does not run (a
    /// condition, a count) are counted and match nothing. The default: only the start symbol.
    fn runs(&self, nt: NonterminalId) -> bool {
        nt == self.grammar().start()
    }

    /// Whether `rule` prints as its only child (`Start = Block`), so that programs differing
    /// only in such rules print alike: the thesis' driver skips a program printed as an
    /// earlier one. The default: no rule does.
    fn prints_as_child(&self, rule: RuleId) -> bool {
        let _ = rule;
        false
    }

    /// Empties `arena` for reuse (the thesis' beam compiles each candidate afresh). The
    /// default replaces it with a new one; a domain can keep its buffers instead.
    fn reset(&self, arena: &mut Self::Arena) {
        *arena = Self::Arena::default();
    }

    /// For observational equivalence of subprograms: feeds `hasher` everything `part` does
    /// when run (or evaluated) from each of `contexts`, and returns `true`; or returns `false`
    /// when parts of this kind are not compared (they are then never discarded). The default
    /// compares nothing.
    fn observe(
        &self,
        arena: &Self::Arena,
        part: Self::Part,
        contexts: &[&Self::State],
        hasher: &mut dyn Hasher,
    ) -> bool {
        let _ = (arena, part, contexts, hasher);
        false
    }

    /// For trace signatures ([`crate::Equivalence::Trace`]): whether this domain computes
    /// [meanings](Domain::meaning) for `problem` in a search of programs of depth at most
    /// `max_depth`, and whether its run budget can bind there; `None` (the default) when it
    /// does not, and the search falls back to observational equivalence.
    fn trace_support(
        &self,
        problem: &Problem<Self::State>,
        max_depth: usize,
    ) -> Option<TraceSupport> {
        let _ = (problem, max_depth);
        None
    }

    /// For trace signatures: what `ask.part` does from each context of `ask.at` (see
    /// [`MeaningRequest`]), written to `out` (as long as `ask.at`); or `false` when parts of
    /// this kind have no signature (they are never left out, and neither is a parent that
    /// needs theirs). See [`crate::signature`] for how steps compose.
    fn meaning(&self, ask: &MeaningRequest<'_, '_, Self>, out: &mut [Step]) -> bool {
        let _ = (ask, out);
        false
    }
}

/// What [`Domain::meaning`] is asked about one part the bank just made. It only borrows, so
/// the bank makes one per signed part without allocating.
pub struct MeaningRequest<'a, 'p, D: Domain + ?Sized> {
    /// Where the part's code lives.
    pub arena: &'a D::Arena,
    /// The rule that made the part.
    pub rule: RuleId,
    /// The part.
    pub part: D::Part,
    /// The children's signatures (`None` for a child without one), each indexed by context.
    pub children: &'a [Option<&'a [Step]>],
    /// Every context of the problem's traces.
    pub contexts: &'a Contexts<'p, D::State>,
    /// The contexts to sign from.
    pub at: &'a [u32],
    /// Whether steps carry their work: only when [`Domain::trace_support`] gave a work limit.
    pub track_work: bool,
}

/// Compiles a whole tree into `arena`, bottom-up through [`Domain::compose`].
pub fn compile<D: Domain>(domain: &D, arena: &mut D::Arena, program: &Program) -> Option<D::Part> {
    let children = program
        .children
        .iter()
        .map(|c| compile(domain, arena, c))
        .collect::<Option<Vec<_>>>()?;
    domain.compose(arena, program.rule, &children)
}

//! The search loop: enumerate candidates in cost order, run each on every example, stop on the
//! first that matches, and say why the search stopped.
//!
//! The engine knows domains only through [`Domain`]: a grammar and a way to run a program tree
//! from a state while reporting the states it passes through. A [`Problem`] is a list of
//! [`Example`]s (input, demonstrated trace, output) and a [`MatchMode`].
//!
//! ```
//! use tracesynth_engine::{search, CostModel, Domain, Example, Limits, MatchMode, Problem, StopReason};
//! use tracesynth_grammar::{Grammar, RuleId};
//!
//! /// Counter = inc | dbl | (Counter; Counter): programs on integers, compiled to op lists.
//! struct Counter(Grammar);
//! impl Domain for Counter {
//!     type State = i64;
//!     type Part = (usize, usize); // a range of the op buffer
//!     type Arena = Vec<u16>; // ops: rule ids of inc and dbl
//!     fn grammar(&self) -> &Grammar { &self.0 }
//!     fn compose(&self, ops: &mut Vec<u16>, rule: RuleId, kids: &[(usize, usize)]) -> Option<(usize, usize)> {
//!         let start = ops.len();
//!         match kids {
//!             [] => ops.push(rule.0),
//!             _ => for &(a, b) in kids { ops.extend_from_within(a..b) },
//!         }
//!         Some((start, ops.len()))
//!     }
//!     fn run(&self, ops: &Vec<u16>, (a, b): (usize, usize), input: &i64, step: &mut dyn FnMut(&i64)) -> bool {
//!         let mut x = *input;
//!         for &op in &ops[a..b] {
//!             if op == 0 { x += 1 } else { x *= 2 }
//!             step(&x);
//!         }
//!         true
//!     }
//! }
//! let mut b = Grammar::builder("counter", "C");
//! let c = b.nonterminal("C");
//! b.rule("inc", c, &[]);
//! b.rule("dbl", c, &[]);
//! b.rule("seq", c, &[c, c]);
//! let domain = Counter(b.build().unwrap());
//! let problem = Problem::new(vec![Example { input: 3, trace: vec![3, 4, 8], output: 8 }], MatchMode::Exact);
//! let result = search(&domain, &problem, &CostModel::uniform(), &Limits::default());
//! assert_eq!(result.stop, StopReason::Solved);
//! assert_eq!(result.program.unwrap().display(domain.grammar()).to_string(), "seq(inc, dbl)");
//! ```

use crate::beam::{root_depths, ShapeBeam, ShapeEnumerator};
use crate::cost::CostModel;
use crate::enumerate::{Admit, Enumerator};
use crate::fit::{measure, used_states, Measure, TraceFit};
use crate::probe::{probe_update, RuleFits};
use serde::{Deserialize, Serialize};
use std::collections::HashSet;
use std::hash::{BuildHasherDefault, Hash, Hasher};
use std::time::{Duration, Instant};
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

/// How one search runs, besides its costs and limits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Options {
    /// Probe cost updates, or none.
    pub probe: Option<Probe>,
    /// Observational equivalence.
    #[serde(default)]
    pub equivalence: Equivalence,
    /// The thesis' shape beam, or `None` for exact cost-ordered enumeration.
    #[serde(default)]
    pub beam: Option<ShapeBeam>,
}

/// One demonstration: an input state, the demonstrated trace and the output state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Example<S> {
    /// The state the program starts from.
    pub input: S,
    /// The demonstrated states in order, starting with the input.
    pub trace: Vec<S>,
    /// The state the program must end in.
    pub output: S,
}

/// When a candidate solves a problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum MatchMode {
    /// The thesis' correctness: on every example the output and the whole trace are equal.
    Exact,
    /// On every example the output is equal; the trace is guidance only.
    Output,
}

/// A synthesis problem: examples and how a candidate must match them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Problem<S> {
    /// The demonstrations.
    pub examples: Vec<Example<S>>,
    /// When a candidate is a solution.
    pub match_mode: MatchMode,
}

impl<S> Problem<S> {
    /// A problem over `examples`.
    pub fn new(examples: Vec<Example<S>>, match_mode: MatchMode) -> Problem<S> {
        Problem {
            examples,
            match_mode,
        }
    }
}

/// The limits of one search.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// At most this many candidates are enumerated and evaluated.
    pub budget: u64,
    /// Candidates have depth at most this, depth counted as the thesis and Herb.jl count it:
    /// the number of nodes on the longest root-to-leaf path, so a single node has depth 1 and
    /// the thesis' four-action sequences `Start(Block(A; Block(A; Block(A; Block(A)))))` have
    /// depth 6. The enumerator recurses once per level, so keep it modest (the thesis: 8; the
    /// Python API allows 64).
    pub max_depth: usize,
    /// Candidates have at most this many nodes.
    pub max_size: usize,
    /// Wall-clock limit, if any (the only limit that can make results depend on the machine).
    pub time_limit: Option<Duration>,
}

impl Default for Limits {
    /// The thesis' setting: 100,000 programs, max depth 8; 12 nodes as its shape pruning.
    fn default() -> Self {
        Limits {
            budget: 100_000,
            max_depth: 8,
            max_size: 12,
            time_limit: None,
        }
    }
}

/// Why a search stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopReason {
    /// A candidate matched every example.
    Solved,
    /// The budget of candidates was spent.
    BudgetSpent,
    /// Every program within the depth and size limits was tried.
    SpaceExhausted,
    /// A Probe cycle ended without a better partial solution (the thesis' schedule).
    NoImprovement,
    /// The time limit passed.
    TimeLimit,
}

/// What Probe measures a partial solution by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FitSignal {
    /// Demonstrated states reached in order ([`crate::trace_fit`]), using at most
    /// `max_states` intermediate states of each trace (the thesis' RQ3; `None`: all).
    Trace {
        /// The cap on intermediate states.
        max_states: Option<usize>,
    },
    /// Examples whose output is matched ([`crate::io_fit`]): the original Probe.
    Io,
}

/// What Probe does when a cycle ends without a better partial solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Schedule {
    /// Stop with [`StopReason::NoImprovement`] (the thesis' schedule).
    StopWithoutImprovement,
    /// Keep enumerating under the current costs until the budget is spent.
    KeepSearching,
}

/// Probe: learn rule costs from partial solutions while searching, as the thesis' code does
/// (`src/main.jl`, `run_depth_iter_for_problem`; `../shared/thesis-data/README.md`, point 8).
///
/// A candidate reaching at least one demonstrated state (one example's output, with IO fit)
/// is a partial solution. Only a partial solution that *improves* on the best so far (more
/// states reached; or as many and fewer extra states; or as many of both and fewer nodes)
/// updates the costs: each rule it uses, at the depth it uses it, keeps the best fit (what the
/// candidate reached over the number of examples, at most 1: the thesis' `τ_s / |τ|`), and the
/// costs become [`crate::probe_update`] of the *initial* costs at once. Under the thesis' beam
/// the new costs rank the next combine step and cost the shapes it keeps; exact enumeration
/// fixes its costs per bank, so there they apply from the next reset. Every `cycle` programs
/// evaluated since the last reset (a printed duplicate is not evaluated, so it does not count),
/// if the best improved in the cycle the bank resets (at most `max_resets` times; after that
/// the search goes on without resetting), else the search stops or, with
/// [`Schedule::KeepSearching`], goes on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Probe {
    /// What a partial solution is measured by.
    pub fit: FitSignal,
    /// Update costs per node depth, or per rule.
    pub depth_aware: bool,
    /// Candidates per cycle (the thesis: 20,000).
    pub cycle: u64,
    /// What happens after a cycle without improvement.
    pub schedule: Schedule,
    /// The most resets of one search (the thesis: 100).
    pub max_resets: u32,
}

impl Probe {
    /// The thesis' Probe with traces: trace fit on all states, depth-aware or not, cycles of
    /// 20,000 candidates, stop without improvement, at most 100 resets.
    pub fn thesis(depth_aware: bool) -> Probe {
        Probe {
            fit: FitSignal::Trace { max_states: None },
            depth_aware,
            cycle: 20_000,
            schedule: Schedule::StopWithoutImprovement,
            max_resets: 100,
        }
    }
}

/// What a search found and what it cost.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SearchResult {
    /// The solution, when one was found.
    pub program: Option<Program>,
    /// Its cost under the costs in force when it was found.
    pub cost: Option<f64>,
    /// Why the search stopped.
    pub stop: StopReason,
    /// Candidates enumerated and evaluated (the thesis' "steps"), the solution and those
    /// discarded as equivalent included.
    pub enumerated: u64,
    /// Candidates discarded as equivalent to an earlier one ([`Equivalence`]).
    pub equivalent: u64,
    /// Subprograms left out of the bank as equivalent to an earlier one ([`Equivalence`]).
    pub pruned: u64,
    /// Candidates counted but not evaluated because they print as an earlier one (the
    /// thesis' beam yields a program once per type that can hold it: `move` as an Action,
    /// a Block and a Start program).
    #[serde(default)]
    pub duplicates: u64,
    /// Bank resets by Probe.
    pub resets: u32,
    /// The best partial-solution fit seen (in `[0, 1]`; 1 for a solved problem), with Probe.
    pub best_fit: Option<f64>,
    /// Wall time of the search.
    pub seconds: f64,
}

/// Enumerates candidates in nondecreasing cost until one matches every example.
pub fn search<D: Domain>(
    domain: &D,
    problem: &Problem<D::State>,
    costs: &CostModel,
    limits: &Limits,
) -> SearchResult {
    search_with(domain, problem, costs, limits, &Options::default())
}

/// [`search`], with Probe updating the costs from partial solutions and observational
/// equivalence as `options` say.
pub fn search_with<D: Domain>(
    domain: &D,
    problem: &Problem<D::State>,
    costs: &CostModel,
    limits: &Limits,
    options: &Options,
) -> SearchResult {
    let started = Instant::now();
    let grammar = domain.grammar();
    let mut learner = options.probe.map(|p| {
        Learner::new(
            p,
            costs,
            limits.max_depth,
            grammar.len(),
            problem.examples.len(),
        )
    });
    let evaluator = Evaluator::new(problem, options);
    let contexts = contexts(problem);
    let roots = root_depths(grammar, |nt| domain.runs(nt));
    let mut candidates = Candidates::new(domain, &contexts, costs, limits, options, &roots);
    let (mut seen, mut printed) = (Seen::default(), Seen::default());
    let (mut enumerated, mut equivalent, mut duplicates, mut pruned) = (0, 0, 0, 0);
    let mut nodes = Vec::new();
    let (stop, found) = loop {
        if !candidates.counts_like_the_thesis() && enumerated >= limits.budget {
            break (StopReason::BudgetSpent, None);
        }
        if limits
            .time_limit
            .is_some_and(|t| enumerated % 256 == 0 && started.elapsed() >= t)
        {
            break (StopReason::TimeLimit, None);
        }
        let Some(cost) = candidates.next() else {
            break (StopReason::SpaceExhausted, None);
        };
        enumerated += 1;
        // The thesis' driver counts the program that reaches its budget without evaluating it.
        if candidates.counts_like_the_thesis() && enumerated >= limits.budget {
            break (StopReason::BudgetSpent, None);
        }
        if candidates
            .printed(domain)
            .is_some_and(|key| !printed.insert(key))
        {
            duplicates += 1;
            continue;
        }
        if learner.as_mut().is_some_and(|l| !l.tick()) {
            break (StopReason::NoImprovement, None);
        }
        let run = match candidates.compiled(domain) {
            (arena, Some(part)) => evaluator.evaluate(domain, arena, part),
            (_, None) => Run::nothing(),
        };
        if run.solved {
            let program = wrapped(grammar, candidates.lhs(grammar), candidates.program());
            break (StopReason::Solved, Some((program, cost)));
        }
        let fresh = run.signature.is_none_or(|h| seen.insert(h));
        equivalent += u64::from(!fresh);
        let Some(learner) = learner.as_mut() else {
            continue;
        };
        if fresh {
            candidates.nodes(&mut nodes);
            if learner.learn(&nodes, run.fit, candidates.size(), grammar) {
                candidates.set_costs(&learner.costs);
            }
        }
        if learner.reset_now() {
            pruned += candidates.pruned();
            candidates =
                Candidates::new(domain, &contexts, &learner.costs, limits, options, &roots);
            seen.clear();
        }
    };
    let solved = found.is_some();
    let (program, cost) = found.unzip();
    SearchResult {
        program,
        cost,
        stop,
        enumerated,
        equivalent,
        pruned: pruned + candidates.pruned(),
        duplicates,
        resets: learner.as_ref().map_or(0, |l| l.resets),
        best_fit: learner.as_ref().map(|l| {
            if solved {
                1.0
            } else {
                l.best.map_or(0.0, |b| b.fit.fraction())
            }
        }),
        seconds: started.elapsed().as_secs_f64(),
    }
}

/// Where candidates come from: the exact cost-ordered bank, or the thesis' shape beam.
enum Candidates<'p, D: Domain> {
    /// The bank compiles every program it admits; the current candidate is item `index` of
    /// the start stream.
    Exact {
        bank: Enumerator<'p, Bank<'p, D>>,
        index: usize,
    },
    /// Each candidate is compiled afresh into `arena` from its nodes, children first.
    Beam {
        shapes: ShapeEnumerator,
        arena: D::Arena,
        parts: Vec<Option<D::Part>>,
        children: Vec<D::Part>,
    },
}

impl<'p, D: Domain> Candidates<'p, D> {
    fn new(
        domain: &'p D,
        contexts: &'p [&'p D::State],
        costs: &CostModel,
        limits: &Limits,
        options: &Options,
        roots: &[usize],
    ) -> Candidates<'p, D> {
        let (grammar, depth, size) = (domain.grammar(), limits.max_depth, limits.max_size);
        match options.beam {
            None => {
                let admit = Bank::new(domain, contexts, options.equivalence, depth);
                Candidates::Exact {
                    bank: Enumerator::with_admit(grammar, costs, depth, size, admit),
                    index: 0,
                }
            }
            Some(beam) => Candidates::Beam {
                shapes: ShapeEnumerator::new(grammar, costs, depth, size, beam, roots),
                arena: D::Arena::default(),
                parts: Vec::new(),
                children: Vec::new(),
            },
        }
    }

    /// Whether steps are counted as the thesis' driver counts them (under its beam).
    fn counts_like_the_thesis(&self) -> bool {
        matches!(self, Candidates::Beam { .. })
    }

    /// Makes the next candidate current; its cost.
    fn next(&mut self) -> Option<f64> {
        match self {
            Candidates::Exact { bank, index } => {
                let (i, cost) = bank.next_candidate()?;
                *index = i;
                Some(cost)
            }
            Candidates::Beam { shapes, .. } => shapes.next_candidate(),
        }
    }

    /// Under the beam, a hash of how the current candidate prints: its rules in preorder
    /// without those that print as their child ([`Domain::prints_as_child`]); a rule's arity
    /// is fixed, so the sequence determines the printed tree.
    fn printed(&self, domain: &D) -> Option<u64> {
        let Candidates::Beam { shapes, .. } = self else {
            return None;
        };
        let mut hasher = ResultHasher::default();
        for (rule, _, _) in shapes.nodes() {
            if !domain.prints_as_child(rule) {
                hasher.write_u64(u64::from(rule.0));
            }
        }
        Some(hasher.finish())
    }

    /// Replaces the costs of a beam at once (exact enumeration keeps its costs until a reset).
    fn set_costs(&mut self, costs: &CostModel) {
        if let Candidates::Beam { shapes, .. } = self {
            shapes.set_costs(costs);
        }
    }

    /// The current candidate's arena and part, compiled under the beam from its nodes,
    /// children first (`None` when it did not compile, or its type does not run).
    fn compiled(&mut self, domain: &D) -> (&D::Arena, Option<D::Part>) {
        match self {
            Candidates::Exact { bank, index } => {
                let admitted = bank.admitter();
                let start = admitted.domain.grammar().start();
                (
                    &admitted.arena,
                    Some(admitted.parts[0][start.0 as usize][*index]),
                )
            }
            Candidates::Beam {
                shapes,
                arena,
                parts,
                children,
            } => {
                domain.reset(arena);
                parts.clear();
                parts.resize(shapes.size(), None);
                if domain.runs(shapes.lhs()) {
                    for at in (0..shapes.size()).rev() {
                        let (rule, _, kids) = shapes.node(at);
                        children.clear();
                        children.extend(kids.iter().filter_map(|&k| parts[k]));
                        if children.len() == kids.len() {
                            parts[at] = domain.compose(arena, rule, children);
                        }
                    }
                }
                (arena, parts.first().copied().flatten())
            }
        }
    }

    /// The nonterminal of the current candidate.
    fn lhs(&self, grammar: &Grammar) -> NonterminalId {
        match self {
            Candidates::Exact { .. } => grammar.start(),
            Candidates::Beam { shapes, .. } => shapes.lhs(),
        }
    }

    fn program(&self) -> Program {
        match self {
            Candidates::Exact { bank, index } => bank.program(*index),
            Candidates::Beam { shapes, .. } => shapes.program(),
        }
    }

    /// The current candidate's (rule, cost row) per node: the row of a node at depth `d`
    /// (the root at 1) is `d - 1`.
    fn nodes(&self, out: &mut Vec<(RuleId, usize)>) {
        match self {
            Candidates::Exact { bank, index } => bank.nodes(*index, out),
            Candidates::Beam { shapes, .. } => {
                out.clear();
                out.extend(shapes.nodes().map(|(rule, depth, _)| (rule, depth - 1)));
            }
        }
    }

    fn size(&self) -> usize {
        match self {
            Candidates::Exact { bank, index } => bank.size(*index),
            Candidates::Beam { shapes, .. } => shapes.size(),
        }
    }

    /// Subprograms left out of the bank as equivalent.
    fn pruned(&self) -> u64 {
        match self {
            Candidates::Exact { bank, .. } => bank.admitter().pruned,
            Candidates::Beam { .. } => 0,
        }
    }
}

/// `program`, of nonterminal `lhs`, as a program of the start symbol: under the shortest
/// chain of one-child rules from the start symbol down to `lhs` (`Start(Block=Action(move))`
/// for the action `move`), which changes nothing it does. Returned as it is when there is no
/// such chain.
fn wrapped(grammar: &Grammar, lhs: NonterminalId, program: Program) -> Program {
    // Breadth-first from `lhs` up through the rules that wrap one nonterminal.
    let mut via: Vec<Option<Option<RuleId>>> = vec![None; grammar.nonterminals().len()];
    via[lhs.0 as usize] = Some(None);
    let mut frontier = vec![lhs];
    while !frontier.is_empty() && via[grammar.start().0 as usize].is_none() {
        let mut next = Vec::new();
        for (i, rule) in grammar.rules().iter().enumerate() {
            if let [child] = rule.children[..] {
                if frontier.contains(&child) && via[rule.lhs.0 as usize].is_none() {
                    via[rule.lhs.0 as usize] = Some(Some(RuleId(i as u16)));
                    next.push(rule.lhs);
                }
            }
        }
        frontier = next;
    }
    let mut at = grammar.start();
    let mut chain = Vec::new();
    while let Some(Some(rule)) = via[at.0 as usize] {
        chain.push(rule);
        at = grammar.rule(rule).children[0];
    }
    if at != lhs {
        return program;
    }
    chain
        .into_iter()
        .rev()
        .fold(program, |inner, rule| Program::new(rule, vec![inner]))
}

/// The states a subprogram can start from in a solution: every input and demonstrated state,
/// each once.
fn contexts<S: PartialEq>(problem: &Problem<S>) -> Vec<&S> {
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
struct Prehashed(u64);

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
type Seen = HashSet<u64, BuildHasherDefault<Prehashed>>;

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
    fn mix(&mut self, word: u64) {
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
struct Bank<'p, D: Domain> {
    domain: &'p D,
    arena: D::Arena,
    /// `parts[offset][nonterminal][item]`.
    parts: Vec<Vec<Vec<D::Part>>>,
    children: Vec<D::Part>,
    /// With observational equivalence: the contexts and each stream's results seen.
    equivalence: Option<Observed<'p, D::State>>,
    /// `N` when the start symbol's only rule is `Start = N`.
    wrapped: Option<NonterminalId>,
    pruned: u64,
}

impl<'p, D: Domain> Bank<'p, D> {
    fn new(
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

/// Runs candidates on the examples and measures what every purpose needs, once.
struct Evaluator<'p, S> {
    problem: &'p Problem<S>,
    /// The demonstrated states trace fit looks for, per example (empty without trace fit).
    wanted: Vec<Vec<&'p S>>,
    fit: Option<FitSignal>,
    equivalence: bool,
}

/// What one candidate did on all examples.
struct Run {
    solved: bool,
    /// Trace fit, or for IO fit the examples matched out of all (with no extra states).
    fit: TraceFit,
    /// The hash of its results, with observational equivalence.
    signature: Option<u64>,
}

impl Run {
    /// The run of a candidate that is not a program of the domain: it matches nothing.
    fn nothing() -> Run {
        Run {
            solved: false,
            fit: TraceFit::default(),
            signature: None,
        }
    }
}

impl<'p, S: PartialEq + Hash> Evaluator<'p, S> {
    fn new(problem: &'p Problem<S>, options: &Options) -> Evaluator<'p, S> {
        let fit = options.probe.map(|p| p.fit);
        let wanted = problem
            .examples
            .iter()
            .map(|e| match fit {
                Some(FitSignal::Trace { max_states }) => used_states(e, max_states),
                _ => Vec::new(),
            })
            .collect();
        Evaluator {
            problem,
            wanted,
            fit,
            equivalence: options.equivalence == Equivalence::Observational,
        }
    }

    /// Runs `program` on the examples; without Probe or equivalence, only until one fails.
    fn evaluate<D: Domain<State = S>>(
        &self,
        domain: &D,
        arena: &D::Arena,
        program: D::Part,
    ) -> Run {
        let every = self.fit.is_some() || self.equivalence;
        let mut hasher = self.equivalence.then(ResultHasher::default);
        let mut solved = true;
        let (mut trace, mut outputs) = (TraceFit::default(), 0);
        for (example, wanted) in self.problem.examples.iter().zip(&self.wanted) {
            let m = measure(domain, arena, program, example, wanted, hasher.as_mut());
            solved &= matched(self.problem.match_mode, &m);
            trace.reached += m.reached;
            trace.total += wanted.len();
            trace.extra += m.extra;
            outputs += usize::from(m.output_equal);
            if !solved && !every {
                break;
            }
        }
        let fit = match self.fit {
            Some(FitSignal::Io) => TraceFit {
                reached: outputs,
                total: self.problem.examples.len(),
                extra: 0,
            },
            _ => trace,
        };
        Run {
            solved,
            fit,
            signature: hasher.map(|h| h.finish()),
        }
    }
}

/// The best partial solution's measure, ordered as the thesis orders partial solutions.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Progress {
    fit: TraceFit,
    size: usize,
}

impl Progress {
    /// A better fit ([`TraceFit::better_than`]); at an equal fit, a smaller program.
    fn better_than(&self, other: &Progress) -> bool {
        let same_fit = (self.fit.reached, self.fit.extra) == (other.fit.reached, other.fit.extra);
        self.fit.better_than(&other.fit) || (same_fit && self.size < other.size)
    }
}

/// Probe's state during one search.
struct Learner {
    probe: Probe,
    /// The initial costs, which every update starts from.
    base: CostModel,
    /// The costs in force: the initial ones updated by the fits so far.
    costs: CostModel,
    /// Cost rows of the update: the search's depths when depth-aware, else one.
    rows: usize,
    /// The problem's examples: its traces.
    examples: usize,
    fits: RuleFits,
    best: Option<Progress>,
    improved: bool,
    since_reset: u64,
    reset_due: bool,
    resets: u32,
}

impl Learner {
    fn new(
        probe: Probe,
        costs: &CostModel,
        max_depth: usize,
        rules: usize,
        examples: usize,
    ) -> Learner {
        Learner {
            probe,
            base: costs.clone(),
            costs: costs.clone(),
            examples,
            rows: if probe.depth_aware {
                max_depth.max(1)
            } else {
                1
            },
            fits: RuleFits::new(rules),
            best: None,
            improved: false,
            since_reset: 0,
            reset_due: false,
            resets: 0,
        }
    }

    /// Counts a program about to be evaluated toward the cycle. At the cycle's end, after an
    /// improvement, a reset falls due; without one, `false` when the search stops.
    fn tick(&mut self) -> bool {
        self.since_reset += 1;
        if self.since_reset < self.probe.cycle {
            return true;
        }
        self.since_reset = 0;
        if std::mem::take(&mut self.improved) {
            self.reset_due = true;
            return true;
        }
        self.probe.schedule == Schedule::KeepSearching
    }

    /// Learns from a candidate that reached a demonstrated state, if it improves on the best
    /// partial solution: its rules keep its [coverage](Learner::coverage) at their rows (the
    /// deepest row standing for all below, as the thesis' fit matrix has it) and the costs
    /// are updated. Whether it did.
    fn learn(
        &mut self,
        nodes: &[(RuleId, usize)],
        fit: TraceFit,
        size: usize,
        grammar: &Grammar,
    ) -> bool {
        let progress = Progress { fit, size };
        if fit.reached == 0 || self.best.is_some_and(|b| !progress.better_than(&b)) {
            return false;
        }
        self.best = Some(progress);
        self.improved = true;
        let last = self.rows - 1;
        self.fits.record(
            nodes.iter().map(|&(rule, row)| (rule, row.min(last))),
            self.coverage(fit),
        );
        self.costs = probe_update(
            &self.base,
            &self.fits,
            grammar,
            self.probe.depth_aware,
            self.rows,
        );
        true
    }

    /// The fit Probe records, the thesis' `τ_s / |τ|` (§5.4): what the candidate reached over
    /// the number of traces, one per example, at most 1, as its code computes it
    /// (`clamp(hits / N, 0, 1)` in `update_fit_from_program!`). With trace fit `τ_s` counts
    /// demonstrated states, so reaching one state of each example already fits fully; with IO
    /// fit it counts the examples whose output is matched.
    fn coverage(&self, fit: TraceFit) -> f64 {
        (fit.reached as f64 / self.examples.max(1) as f64).min(1.0)
    }

    /// Whether the bank resets now: a reset is due and fewer than `max_resets` were made.
    fn reset_now(&mut self) -> bool {
        if !std::mem::take(&mut self.reset_due) || self.resets >= self.probe.max_resets {
            return false;
        }
        self.resets += 1;
        self.since_reset = 0;
        self.improved = false;
        true
    }
}

/// Whether `program` matches every example of `problem`.
pub fn solves<D: Domain>(domain: &D, problem: &Problem<D::State>, program: &Program) -> bool {
    let mut arena = D::Arena::default();
    let Some(part) = compile(domain, &mut arena, program) else {
        return false;
    };
    problem.examples.iter().all(|example| {
        matched(
            problem.match_mode,
            &measure(domain, &arena, part, example, &[], None),
        )
    })
}

/// Whether one measured run matches its example under `mode`.
fn matched(mode: MatchMode, m: &Measure) -> bool {
    m.output_equal && (mode == MatchMode::Output || m.trace_equal)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// C = inc | dbl | (C; C) on integers, compiled to op lists; observes nothing, so only
    /// whole candidates are compared.
    struct Counter(Grammar);

    impl Domain for Counter {
        type State = i64;
        type Part = (usize, usize);
        type Arena = Vec<u16>;
        fn grammar(&self) -> &Grammar {
            &self.0
        }
        fn compose(
            &self,
            ops: &mut Vec<u16>,
            rule: RuleId,
            kids: &[(usize, usize)],
        ) -> Option<(usize, usize)> {
            let start = ops.len();
            match kids {
                [] => ops.push(rule.0),
                _ => kids.iter().for_each(|&(a, b)| ops.extend_from_within(a..b)),
            }
            Some((start, ops.len()))
        }
        fn run(
            &self,
            ops: &Vec<u16>,
            (a, b): (usize, usize),
            input: &i64,
            step: &mut dyn FnMut(&i64),
        ) -> bool {
            let mut x = *input;
            for &op in &ops[a..b] {
                x = if op == 0 { x + 1 } else { x * 2 };
                step(&x);
            }
            true
        }
    }

    fn counter() -> Counter {
        let mut b = Grammar::builder("counter", "C");
        let c = b.nonterminal("C");
        b.rule("inc", c, &[]);
        b.rule("dbl", c, &[]);
        b.rule("seq", c, &[c, c]);
        Counter(b.build().unwrap())
    }

    #[test]
    fn candidates_with_equal_results_are_discarded_and_counted() {
        let d = counter();
        // Unreachable: 5 -> 1000 exactly is not in the small space, so the budget ends both.
        let problem = Problem::new(
            vec![Example {
                input: 5,
                trace: vec![5, 1000],
                output: 1000,
            }],
            MatchMode::Exact,
        );
        let limits = Limits {
            budget: 500,
            max_depth: 4,
            ..Limits::default()
        };
        let run = |equivalence| {
            let options = Options {
                equivalence,
                ..Options::default()
            };
            search_with(&d, &problem, &CostModel::uniform(), &limits, &options)
        };
        let (off, on) = (run(Equivalence::Off), run(Equivalence::Observational));
        assert_eq!((off.enumerated, on.enumerated), (500, 500));
        assert_eq!(off.equivalent, 0);
        // seq(seq(a, b), c) and seq(a, seq(b, c)) run the same ops: each such pair is one
        // discard, so there are many.
        assert!(on.equivalent > 100, "{on:?}");
        assert_eq!(on.pruned, 0, "Counter observes no subprogram");
        // Every distinct op list up to 8 ops is enumerated exactly once among the others.
        let limits = Limits {
            budget: 1_000_000,
            max_depth: 4,
            max_size: 7,
            ..Limits::default()
        };
        let options = Options {
            equivalence: Equivalence::Observational,
            ..Options::default()
        };
        let all = search_with(&d, &problem, &CostModel::uniform(), &limits, &options);
        assert_eq!(all.stop, StopReason::SpaceExhausted);
        // Programs of size 1, 3, 5, 7 are 1, 2, 3, 4 ops; 2 + 4 + 8 + 16 distinct op lists.
        assert_eq!(all.enumerated - all.equivalent, 2 + 4 + 8 + 16);
    }

    /// S = C (printing as C); C = inc | dbl | seq(C, C); counts its runs.
    struct Wrapped(Counter, std::cell::Cell<u64>);

    impl Domain for Wrapped {
        type State = i64;
        type Part = (usize, usize);
        type Arena = Vec<u16>;
        fn grammar(&self) -> &Grammar {
            &self.0 .0
        }
        fn compose(
            &self,
            ops: &mut Vec<u16>,
            rule: RuleId,
            kids: &[(usize, usize)],
        ) -> Option<(usize, usize)> {
            self.0.compose(ops, RuleId(rule.0.saturating_sub(1)), kids)
        }
        fn run(
            &self,
            ops: &Vec<u16>,
            part: (usize, usize),
            input: &i64,
            step: &mut dyn FnMut(&i64),
        ) -> bool {
            self.1.set(self.1.get() + 1);
            self.0.run(ops, part, input, step)
        }
        fn runs(&self, _: NonterminalId) -> bool {
            true
        }
        fn prints_as_child(&self, rule: RuleId) -> bool {
            rule.0 == 0
        }
    }

    fn wrapped() -> Wrapped {
        let mut b = Grammar::builder("wrapped", "S");
        let (s, c) = (b.nonterminal("S"), b.nonterminal("C"));
        b.rule("S", s, &[c]);
        b.rule("inc", c, &[]);
        b.rule("dbl", c, &[]);
        b.rule("seq", c, &[c, c]);
        Wrapped(Counter(b.build().unwrap()), std::cell::Cell::new(0))
    }

    fn unreachable_problem() -> Problem<i64> {
        let example = Example {
            input: 5,
            trace: vec![5, 1000],
            output: 1000,
        };
        Problem::new(vec![example], MatchMode::Exact)
    }

    #[test]
    fn point_7_under_the_beam_duplicates_and_the_budgeth_program_are_counted_not_run() {
        let d = wrapped();
        let limits = Limits {
            budget: 60,
            ..Limits::default()
        };
        let options = Options {
            beam: Some(ShapeBeam::thesis()),
            ..Options::default()
        };
        let r = search_with(
            &d,
            &unreachable_problem(),
            &CostModel::uniform(),
            &limits,
            &options,
        );
        assert_eq!((r.stop, r.enumerated), (StopReason::BudgetSpent, 60));
        // inc and dbl come as C programs, then again as S(inc), S(dbl): printed alike.
        assert!(r.duplicates >= 2, "{r:?}");
        assert_eq!(d.1.get(), 60 - 1 - r.duplicates, "runs: {r:?}");
        // Exact enumeration yields start programs only, each once, and runs its budget.
        let exact = search_with(
            &d,
            &unreachable_problem(),
            &CostModel::uniform(),
            &limits,
            &Options::default(),
        );
        assert_eq!((exact.enumerated, exact.duplicates), (60, 0));
    }

    #[test]
    fn a_solution_of_another_type_is_returned_under_the_start_symbol() {
        let d = wrapped();
        let example = Example {
            input: 3,
            trace: vec![3, 4, 8],
            output: 8,
        };
        let problem = Problem::new(vec![example], MatchMode::Exact);
        let options = Options {
            beam: Some(ShapeBeam::thesis()),
            ..Options::default()
        };
        let r = search_with(
            &d,
            &problem,
            &CostModel::uniform(),
            &Limits::default(),
            &options,
        );
        assert_eq!(r.stop, StopReason::Solved);
        let program = r.program.unwrap();
        assert_eq!(program.display(d.grammar()).to_string(), "S(seq(inc, dbl))");
    }

    fn fit(reached: usize, extra: usize) -> TraceFit {
        TraceFit {
            reached,
            total: 4,
            extra,
        }
    }

    #[test]
    fn probe_learns_only_from_improving_partial_solutions_at_once() {
        let g = wrapped().0 .0;
        let probe = Probe {
            cycle: 3,
            ..Probe::thesis(true)
        };
        let base = CostModel::uniform();
        // Four examples: the fit is the states reached over 4, at most 1.
        let mut learner = Learner::new(probe, &base, 4, g.len(), 4);
        let (inc, dbl, seq) = (RuleId(1), RuleId(2), RuleId(3));
        let at = |rule, row| (rule, row);
        // (nodes, fit, size, improves?)
        type Partial = (Vec<(RuleId, usize)>, TraceFit, usize, bool);
        let sequence: Vec<Partial> = vec![
            (vec![at(inc, 1)], fit(0, 0), 1, false), // reaches nothing
            (vec![at(seq, 1), at(inc, 2), at(dbl, 2)], fit(2, 3), 3, true),
            (vec![at(dbl, 1)], fit(2, 3), 3, false), // equal everywhere: not better
            (vec![at(dbl, 1)], fit(2, 3), 4, false), // bigger
            (vec![at(inc, 1)], fit(2, 2), 9, true),  // fewer extra states
            (vec![at(dbl, 1)], fit(2, 2), 1, true),  // as good, smaller
            (vec![at(seq, 3)], fit(1, 0), 1, false), // fewer states reached
            (vec![at(seq, 1), at(inc, 7)], fit(3, 9), 30, true), // more states; row 7 is row 3
        ];
        let mut fits = RuleFits::new(g.len());
        let mut expected = base.clone();
        for (i, (nodes, f, size, improves)) in sequence.into_iter().enumerate() {
            let learned = learner.learn(&nodes, f, size, &g);
            assert_eq!(learned, improves, "partial solution {i}");
            if improves {
                let coverage = f.reached as f64 / 4.0;
                fits.record(nodes.iter().map(|&(r, d)| (r, d.min(3))), coverage);
                expected = probe_update(&base, &fits, &g, true, 4);
            }
            assert_eq!(learner.costs, expected, "after {i}");
        }
        assert_eq!(
            fits.at(inc, 3),
            0.75,
            "the deepest row stands for the rows below it"
        );
        assert_eq!(
            fits.at(seq, 3),
            0.0,
            "a non-improving program teaches nothing"
        );
        assert_eq!(
            learner.coverage(fit(9, 0)),
            1.0,
            "more states than traces fit fully"
        );
        // The cycle: after an improvement a reset falls due at the third program...
        assert!(learner.tick() && learner.tick() && learner.tick());
        assert!(learner.reset_now() && !learner.reset_now());
        assert_eq!(learner.resets, 1);
        // ...and a cycle without one stops the search, unless it keeps searching.
        assert!(learner.tick() && learner.tick() && !learner.tick());
        learner.probe.schedule = Schedule::KeepSearching;
        assert!(learner.tick() && learner.tick() && learner.tick());
        assert!(!learner.reset_now());
    }
}

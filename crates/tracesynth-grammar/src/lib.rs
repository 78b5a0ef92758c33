//! Grammars, production rules and program trees, independent of any domain.
//!
//! A [`Grammar`] is a context-free grammar given as a list of production [`Rule`]s; a
//! [`Program`] is a derivation tree whose nodes are rule applications. The synthesis engine
//! builds, counts and costs programs only through these types, so it never needs to know
//! which domain (Karel, robot-and-ball, SyGuS) a grammar describes.
//!
//! # Depth
//! This is the one place that defines depth for the whole project; everything else links here.
//! Depth is counted in nodes, as Herb.jl's `depth` and the thesis count it (its benchmark's
//! depth 6, 7 and 8 problems, §6.1.1-6.1.2, and its search limit "max depth 8"):
//! - a node's **depth** is the number of nodes on the path from the root to it, the root
//!   included, so the root has depth 1 and its children depth 2;
//! - a program's **depth** ([`Program::depth`]) is the depth of its deepest node: the number
//!   of nodes on its longest root-to-leaf path, so a leaf alone has depth 1. The thesis'
//!   four-action sequences `Start(Block=(A; Block=(A; Block=(A; Block=A))))` have 9 nodes and
//!   depth 6.
//!
//! Per-depth tables (depth-aware costs `cost(rule, d)`, rule counts, Probe's fits) are stored
//! with **row `d` for the nodes at depth `d + 1`**: [`Program::nodes_with_depth`] yields that
//! row index (the root's is 0), which is the number of edges above the node, the "depth, root
//! at 0" of the thesis' §5.2 and the row labels of its Tables 5.1 and 5.2. Where such a row is
//! shown to a user it is labelled with the node depth, `d + 1`.
//!
//! ```
//! use tracesynth_grammar::{Grammar, Program};
//! // Expr = x | (Expr + Expr)
//! let mut g = Grammar::builder("toy", "Expr");
//! let expr = g.nonterminal("Expr");
//! let x = g.rule("x", expr, &[]);
//! let plus = g.rule("+", expr, &[expr, expr]);
//! let g = g.build().unwrap();
//! let p = Program::new(plus, vec![Program::leaf(x), Program::new(plus, vec![Program::leaf(x), Program::leaf(x)])]);
//! g.check(&p).unwrap();
//! assert_eq!(p.size(), 5);
//! // x + (x + x): three nodes on the longest path.
//! assert_eq!(p.depth(), 3);
//! assert_eq!(Program::leaf(x).depth(), 1);
//! // Row indices, root 0: the root, its two children, the inner sum's two leaves.
//! let rows: Vec<usize> = p.nodes_with_depth().map(|(_, d)| d).collect();
//! assert_eq!(rows, vec![0, 1, 1, 2, 2]);
//! ```

#![deny(missing_docs)]

use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};
use std::fmt;

mod sample;
pub use sample::{check_depths, check_range, stream_seed, ProgramCounts};

/// Index of a nonterminal in its [`Grammar`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct NonterminalId(pub u16);

/// Index of a production rule in its [`Grammar`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct RuleId(pub u16);

/// A production rule `lhs -> name(children...)`.
///
/// `children` are the nonterminals of the right-hand side, in order; a rule without children
/// is a terminal rule (a leaf of every tree that uses it).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Rule {
    /// A short human-readable name, unique within the grammar (`"move"`, `"WHILE"`).
    pub name: String,
    /// The nonterminal this rule expands.
    pub lhs: NonterminalId,
    /// The nonterminals of the right-hand side, in order.
    pub children: Vec<NonterminalId>,
}

/// A context-free grammar: nonterminals, rules and a start symbol.
///
/// Built with [`Grammar::builder`]; [`GrammarBuilder::build`] rejects grammars in which a
/// nonterminal has no rules or cannot derive a finite tree, so every grammar that exists can
/// generate programs.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Grammar {
    name: String,
    nonterminals: Vec<String>,
    rules: Vec<Rule>,
    start: NonterminalId,
    /// Rules of each nonterminal, indexed by nonterminal.
    by_lhs: Vec<Vec<RuleId>>,
    /// Smallest depth of a tree rooted at each nonterminal.
    min_depth: Vec<usize>,
}

/// Why a grammar or a program was rejected.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum GrammarError {
    /// The start symbol was never declared as a nonterminal.
    UnknownStart(String),
    /// Two rules share a name.
    DuplicateRule(String),
    /// A nonterminal has no rules, or every rule of it recurses forever.
    Unproductive(String),
    /// A program node uses a rule id the grammar does not have.
    UnknownRule(u16),
    /// A program node uses a rule for the wrong nonterminal or with the wrong number of children.
    IllTyped {
        /// The rule at the offending node.
        rule: String,
        /// What was expected there.
        expected: String,
    },
}

impl fmt::Display for GrammarError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GrammarError::UnknownStart(s) => write!(f, "start symbol {s:?} is not a nonterminal"),
            GrammarError::DuplicateRule(s) => write!(f, "two rules are named {s:?}"),
            GrammarError::Unproductive(s) => {
                write!(f, "nonterminal {s:?} cannot derive any finite program")
            }
            GrammarError::UnknownRule(r) => write!(f, "rule id {r} is not in the grammar"),
            GrammarError::IllTyped { rule, expected } => {
                write!(f, "rule {rule:?} used where {expected} was expected")
            }
        }
    }
}

impl std::error::Error for GrammarError {}

/// Collects nonterminals and rules; see [`Grammar::builder`].
#[derive(Debug)]
pub struct GrammarBuilder {
    name: String,
    start: String,
    nonterminals: Vec<String>,
    rules: Vec<Rule>,
}

impl GrammarBuilder {
    /// Declares (or looks up) a nonterminal by name.
    pub fn nonterminal(&mut self, name: &str) -> NonterminalId {
        let index = match self.nonterminals.iter().position(|n| n == name) {
            Some(i) => i,
            None => {
                self.nonterminals.push(name.to_string());
                self.nonterminals.len() - 1
            }
        };
        NonterminalId(index as u16)
    }

    /// Adds the rule `lhs -> name(children...)` and returns its id.
    pub fn rule(&mut self, name: &str, lhs: NonterminalId, children: &[NonterminalId]) -> RuleId {
        self.rules.push(Rule {
            name: name.to_string(),
            lhs,
            children: children.to_vec(),
        });
        RuleId((self.rules.len() - 1) as u16)
    }

    /// Checks the grammar and builds it.
    pub fn build(self) -> Result<Grammar, GrammarError> {
        let start = self
            .nonterminals
            .iter()
            .position(|n| *n == self.start)
            .ok_or_else(|| GrammarError::UnknownStart(self.start.clone()))?;
        for (i, r) in self.rules.iter().enumerate() {
            if self.rules[..i].iter().any(|q| q.name == r.name) {
                return Err(GrammarError::DuplicateRule(r.name.clone()));
            }
        }
        let mut by_lhs = vec![Vec::new(); self.nonterminals.len()];
        for (i, r) in self.rules.iter().enumerate() {
            by_lhs[r.lhs.0 as usize].push(RuleId(i as u16));
        }
        let min_depth = min_depths(&self.rules, self.nonterminals.len());
        if let Some(i) = min_depth.iter().position(|&h| h == usize::MAX) {
            return Err(GrammarError::Unproductive(self.nonterminals[i].clone()));
        }
        Ok(Grammar {
            name: self.name,
            nonterminals: self.nonterminals,
            rules: self.rules,
            start: NonterminalId(start as u16),
            by_lhs,
            min_depth,
        })
    }
}

/// Fixed point of `h(N) = 1 + min over rules of N of max h(child)`; `usize::MAX` = unproductive.
fn min_depths(rules: &[Rule], n: usize) -> Vec<usize> {
    let mut h = vec![usize::MAX; n];
    loop {
        let mut changed = false;
        for r in rules {
            let deepest = r
                .children
                .iter()
                .map(|c| h[c.0 as usize])
                .max()
                .unwrap_or(0);
            if deepest != usize::MAX && deepest + 1 < h[r.lhs.0 as usize] {
                h[r.lhs.0 as usize] = deepest + 1;
                changed = true;
            }
        }
        if !changed {
            return h;
        }
    }
}

impl Grammar {
    /// Starts a grammar called `name` whose start symbol is the nonterminal `start`.
    pub fn builder(name: &str, start: &str) -> GrammarBuilder {
        GrammarBuilder {
            name: name.to_string(),
            start: start.to_string(),
            nonterminals: Vec::new(),
            rules: Vec::new(),
        }
    }

    /// The grammar's name (`"thesis"`, `"karel"`, ...).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The start symbol.
    pub fn start(&self) -> NonterminalId {
        self.start
    }

    /// All rules, indexed by [`RuleId`].
    pub fn rules(&self) -> &[Rule] {
        &self.rules
    }

    /// The rule with id `id`.
    ///
    /// # Panics
    /// If `id` does not belong to this grammar; ids come from this grammar's builder or
    /// from [`Grammar::rule_id`], and [`Grammar::check`] validates foreign programs first.
    pub fn rule(&self, id: RuleId) -> &Rule {
        &self.rules[id.0 as usize]
    }

    /// The id of the rule named `name`, if any.
    pub fn rule_id(&self, name: &str) -> Option<RuleId> {
        self.rules
            .iter()
            .position(|r| r.name == name)
            .map(|i| RuleId(i as u16))
    }

    /// Number of rules.
    pub fn len(&self) -> usize {
        self.rules.len()
    }

    /// Whether the grammar has no rules (never true for a built grammar).
    pub fn is_empty(&self) -> bool {
        self.rules.is_empty()
    }

    /// Names of all nonterminals, indexed by [`NonterminalId`].
    pub fn nonterminals(&self) -> &[String] {
        &self.nonterminals
    }

    /// The name of a nonterminal.
    pub fn nonterminal_name(&self, id: NonterminalId) -> &str {
        &self.nonterminals[id.0 as usize]
    }

    /// The rules whose left-hand side is `lhs`, in declaration order.
    pub fn rules_for(&self, lhs: NonterminalId) -> &[RuleId] {
        &self.by_lhs[lhs.0 as usize]
    }

    /// The smallest [depth](crate#depth) of any tree rooted at `lhs`.
    pub fn min_depth(&self, lhs: NonterminalId) -> usize {
        self.min_depth[lhs.0 as usize]
    }

    /// Checks that `program` is a well-typed derivation from the start symbol.
    pub fn check(&self, program: &Program) -> Result<(), GrammarError> {
        self.check_at(program, self.start)
    }

    /// Checks that `program` is a well-typed derivation from the nonterminal `lhs`.
    pub fn check_at(&self, program: &Program, lhs: NonterminalId) -> Result<(), GrammarError> {
        let rule = self
            .rules
            .get(program.rule.0 as usize)
            .ok_or(GrammarError::UnknownRule(program.rule.0))?;
        if rule.lhs != lhs || rule.children.len() != program.children.len() {
            return Err(GrammarError::IllTyped {
                rule: rule.name.clone(),
                expected: format!(
                    "a {} with {} children",
                    self.nonterminal_name(lhs),
                    rule.children.len()
                ),
            });
        }
        rule.children
            .iter()
            .zip(&program.children)
            .try_for_each(|(&nt, child)| self.check_at(child, nt))
    }

    /// Counts rule uses per node depth: `counts[row][rule]`, row `d` for the nodes at
    /// [depth](crate#depth) `d + 1` (the root's row is 0).
    ///
    /// The outer vector has one row per depth down to the program's deepest node, every row
    /// `self.len()` long. This is the frequency table of the thesis' Table 5.1.
    pub fn rule_counts_by_depth(&self, program: &Program) -> Vec<Vec<u32>> {
        let mut counts = vec![vec![0u32; self.len()]; program.depth()];
        for (rule, depth) in program.nodes_with_depth() {
            counts[depth][rule.0 as usize] += 1;
        }
        counts
    }

    /// Draws a random program of [depth](crate#depth) at most `max_depth` from the start
    /// symbol.
    ///
    /// At every node a rule is chosen uniformly among the rules of the node's nonterminal
    /// that can still complete within the remaining depth. Returns `None` only when no
    /// program of that depth exists. Deterministic for a given RNG state.
    pub fn random_program<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        max_depth: usize,
    ) -> Option<Program> {
        self.random_at(rng, self.start, max_depth)
    }

    /// [`Grammar::random_program`] from `lhs` instead of the start symbol.
    pub fn random_program_at<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        lhs: NonterminalId,
        max_depth: usize,
    ) -> Option<Program> {
        self.random_at(rng, lhs, max_depth)
    }

    fn random_at<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        lhs: NonterminalId,
        budget: usize,
    ) -> Option<Program> {
        let fits = |r: &RuleId| {
            self.rule(*r)
                .children
                .iter()
                .all(|c| self.min_depth(*c) < budget)
        };
        let candidates = self.rules_for(lhs).iter().filter(|r| fits(r)).count();
        if budget == 0 || candidates == 0 {
            return None;
        }
        let pick = rng.random_range(0..candidates as u32) as usize;
        let rule = *self.rules_for(lhs).iter().filter(|r| fits(r)).nth(pick)?;
        let children = self
            .rule(rule)
            .children
            .iter()
            .map(|&c| self.random_at(rng, c, budget - 1))
            .collect::<Option<Vec<_>>>()?;
        Some(Program::new(rule, children))
    }
}

/// A program: a derivation tree whose nodes are rule applications.
///
/// The tree does not know its grammar; [`Grammar::check`] tells whether it is well-typed.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Program {
    /// The rule applied at this node.
    pub rule: RuleId,
    /// One subtree per nonterminal of the rule's right-hand side.
    pub children: Vec<Program>,
}

impl Program {
    /// A node applying `rule` to `children`.
    pub fn new(rule: RuleId, children: Vec<Program>) -> Program {
        Program { rule, children }
    }

    /// A node without children (a terminal rule).
    pub fn leaf(rule: RuleId) -> Program {
        Program {
            rule,
            children: Vec::new(),
        }
    }

    /// Number of nodes (rule applications).
    pub fn size(&self) -> usize {
        1 + self.children.iter().map(Program::size).sum::<usize>()
    }

    /// The program's [depth](crate#depth): the number of nodes on its longest root-to-leaf
    /// path, so a leaf has depth 1 (Herb.jl's `depth`, the thesis' depth of a program).
    pub fn depth(&self) -> usize {
        1 + self.children.iter().map(Program::depth).max().unwrap_or(0)
    }

    /// Every node's rule with its per-depth row index, in pre-order: 0 for the root, the
    /// node's [depth](crate#depth) minus 1 in general (the index of cost and count rows).
    pub fn nodes_with_depth(&self) -> impl Iterator<Item = (RuleId, usize)> + '_ {
        let mut stack = vec![(self, 0usize)];
        std::iter::from_fn(move || {
            let (node, depth) = stack.pop()?;
            stack.extend(node.children.iter().rev().map(|c| (c, depth + 1)));
            Some((node.rule, depth))
        })
    }

    /// Writes the tree with rule names, e.g. `Start(Block(move))`, for debugging.
    pub fn display<'a>(&'a self, grammar: &'a Grammar) -> impl fmt::Display + 'a {
        TreeDisplay {
            program: self,
            grammar,
        }
    }
}

struct TreeDisplay<'a> {
    program: &'a Program,
    grammar: &'a Grammar,
}

impl fmt::Display for TreeDisplay<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = self
            .grammar
            .rules()
            .get(self.program.rule.0 as usize)
            .map_or("?", |r| r.name.as_str());
        f.write_str(name)?;
        if self.program.children.is_empty() {
            return Ok(());
        }
        f.write_str("(")?;
        for (i, c) in self.program.children.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{}", c.display(self.grammar))?;
        }
        f.write_str(")")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn toy() -> (Grammar, RuleId, RuleId) {
        let mut g = Grammar::builder("toy", "E");
        let e = g.nonterminal("E");
        let x = g.rule("x", e, &[]);
        let plus = g.rule("+", e, &[e, e]);
        (g.build().unwrap(), x, plus)
    }

    #[test]
    fn unproductive_grammar_is_rejected() {
        let mut g = Grammar::builder("loop", "E");
        let e = g.nonterminal("E");
        g.rule("f", e, &[e]);
        assert_eq!(g.build(), Err(GrammarError::Unproductive("E".into())));
    }

    #[test]
    fn duplicate_rule_and_unknown_start_are_rejected() {
        let mut g = Grammar::builder("dup", "E");
        let e = g.nonterminal("E");
        g.rule("x", e, &[]);
        g.rule("x", e, &[]);
        assert_eq!(g.build(), Err(GrammarError::DuplicateRule("x".into())));
        let g = Grammar::builder("nostart", "S");
        assert_eq!(g.build(), Err(GrammarError::UnknownStart("S".into())));
    }

    #[test]
    fn check_rejects_wrong_arity_and_unknown_rules() {
        let (g, x, plus) = toy();
        assert!(g.check(&Program::leaf(plus)).is_err());
        assert!(g.check(&Program::new(x, vec![Program::leaf(x)])).is_err());
        assert_eq!(
            g.check(&Program::leaf(RuleId(9))),
            Err(GrammarError::UnknownRule(9))
        );
    }

    #[test]
    fn rule_counts_by_depth_matches_hand_count() {
        let (g, x, plus) = toy();
        let p = Program::new(
            plus,
            vec![
                Program::leaf(x),
                Program::new(plus, vec![Program::leaf(x), Program::leaf(x)]),
            ],
        );
        assert_eq!(
            g.rule_counts_by_depth(&p),
            vec![vec![0, 1], vec![1, 1], vec![2, 0]]
        );
    }

    #[test]
    fn random_programs_respect_the_depth_bound_and_are_well_typed() {
        let (g, _, _) = toy();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for d in 1..6 {
            for _ in 0..50 {
                let p = g.random_program(&mut rng, d).unwrap();
                assert!(p.depth() <= d);
                g.check(&p).unwrap();
            }
        }
        assert_eq!(g.random_program(&mut rng, 0), None);
    }

    #[test]
    fn programs_round_trip_through_json() {
        let (_, x, plus) = toy();
        let p = Program::new(plus, vec![Program::leaf(x), Program::leaf(x)]);
        let s = serde_json::to_string(&p).unwrap();
        assert_eq!(serde_json::from_str::<Program>(&s).unwrap(), p);
    }
}

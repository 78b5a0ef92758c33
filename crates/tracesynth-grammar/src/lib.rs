//! Grammars, production rules and program trees, independent of any domain.
//!
//! A [`Grammar`] is a context-free grammar given as a list of production [`Rule`]s; a
//! [`Program`] is a derivation tree whose nodes are rule applications. The synthesis engine
//! builds, counts and costs programs only through these types, so it never needs to know
//! which domain (Karel, robot-and-ball, SyGuS) a grammar describes.
//!
//! # Depth
//! The thesis counts depth from the root, which is at depth 0, and two measures follow:
//! - the **node depth** of a rule application, which depth-aware costs `cost(rule, depth)`
//!   use; see [`Program::nodes_with_depth`];
//! - the **depth** of a program, the node depth of its deepest node ([`Program::depth`]): the
//!   benchmark's depth 6, 7 and 8 problems and the search's "max depth 8" use this one.
//!
//! The engine bounds programs by [`Program::height`], the number of nodes on the longest path
//! (`depth + 1`, Herb.jl's `depth`), because that is what the bank's streams are indexed by.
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
//! assert_eq!(p.height(), 3);
//! assert_eq!(p.depth(), 2);
//! let depths: Vec<usize> = p.nodes_with_depth().map(|(_, d)| d).collect();
//! assert_eq!(depths, vec![0, 1, 1, 2, 2]);
//! ```

#![deny(missing_docs)]

use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};
use std::fmt;

mod sample;
pub use sample::{stream_seed, ProgramCounts};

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
    /// Smallest height of a tree rooted at each nonterminal.
    min_height: Vec<usize>,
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
        let min_height = min_heights(&self.rules, self.nonterminals.len());
        if let Some(i) = min_height.iter().position(|&h| h == usize::MAX) {
            return Err(GrammarError::Unproductive(self.nonterminals[i].clone()));
        }
        Ok(Grammar {
            name: self.name,
            nonterminals: self.nonterminals,
            rules: self.rules,
            start: NonterminalId(start as u16),
            by_lhs,
            min_height,
        })
    }
}

/// Fixed point of `h(N) = 1 + min over rules of N of max h(child)`; `usize::MAX` = unproductive.
fn min_heights(rules: &[Rule], n: usize) -> Vec<usize> {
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

    /// The smallest height of any tree rooted at `lhs`.
    pub fn min_height(&self, lhs: NonterminalId) -> usize {
        self.min_height[lhs.0 as usize]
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

    /// Counts rule uses per node depth (root = 0): `counts[depth][rule]`.
    ///
    /// The outer vector has one row per depth up to the program's deepest node, every row
    /// `self.len()` long. This is the frequency table of the thesis' Table 5.1.
    pub fn rule_counts_by_depth(&self, program: &Program) -> Vec<Vec<u32>> {
        let mut counts = vec![vec![0u32; self.len()]; program.height()];
        for (rule, depth) in program.nodes_with_depth() {
            counts[depth][rule.0 as usize] += 1;
        }
        counts
    }

    /// Draws a random program of height at most `max_height` from the start symbol.
    ///
    /// At every node a rule is chosen uniformly among the rules of the node's nonterminal
    /// that can still complete within the remaining height. Returns `None` only when no
    /// program of that height exists. Deterministic for a given RNG state.
    pub fn random_program<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        max_height: usize,
    ) -> Option<Program> {
        self.random_at(rng, self.start, max_height)
    }

    /// [`Grammar::random_program`] from `lhs` instead of the start symbol.
    pub fn random_program_at<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        lhs: NonterminalId,
        max_height: usize,
    ) -> Option<Program> {
        self.random_at(rng, lhs, max_height)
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
                .all(|c| self.min_height(*c) < budget)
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

    /// Number of nodes on the longest root-to-leaf path; a leaf has height 1.
    pub fn height(&self) -> usize {
        1 + self.children.iter().map(Program::height).max().unwrap_or(0)
    }

    /// The depth of the deepest node, the root at depth 0 (the thesis' depth of a program;
    /// `height() - 1`).
    pub fn depth(&self) -> usize {
        self.height() - 1
    }

    /// Every node's rule with its depth from the root (root = 0), in pre-order.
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
    fn random_programs_respect_the_height_bound_and_are_well_typed() {
        let (g, _, _) = toy();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for h in 1..6 {
            for _ in 0..50 {
                let p = g.random_program(&mut rng, h).unwrap();
                assert!(p.height() <= h);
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

//! The robot-and-ball grid domain of the thesis (Example 1, Figure 2.3): a robot on an
//! `n x n` grid fetches a ball. The state is the robot's and the ball's cells, whether the
//! robot holds the ball, and the grid size.
//!
//! The DSL, as a [`Grammar`] the synthesis engine enumerates ([`grid_grammar`]):
//! ```text
//! Start = Sequence
//! Sequence = Operation | (Operation; Sequence)
//! Operation = Transformation | ControlStatement
//! Transformation = moveRight | moveDown | moveLeft | moveUp | drop | grab
//! ControlStatement = IF(Condition, Sequence, Sequence) | WHILE(Condition, Sequence)
//! Condition = atTop | atBottom | atLeft | atRight
//!           | notAtTop | notAtBottom | notAtLeft | notAtRight
//! ```
//!
//! Semantics ([`GridDomain`]): `x` grows to the right and `y` downward, `(0, 0)` is the top
//! left. Nothing ever fails:
//! - a move off the grid does nothing; a robot holding the ball carries it;
//! - `grab` takes the ball when it lies on the robot's cell and the robot holds nothing, and
//!   does nothing otherwise; `drop` puts a held ball down on the robot's cell, and does nothing
//!   when the robot holds none;
//! - `atTop` is `y == 0`, `atBottom` is `y == n - 1`, `atLeft` is `x == 0`, `atRight` is
//!   `x == n - 1`, and `notAt...` their negations;
//! - a `WHILE` whose condition still holds after [`WHILE_CAP_PER_SIDE`]` * n` iterations
//!   fails the run ([`Execution::finished`] is `false`): no program that ends needs more, as
//!   each iteration that changes nothing repeats forever, and a silent stop would let the
//!   synthesizer accept loops that only end by exhaustion (`WHILE(notAtTop, moveRight)` as
//!   "move to the right wall"), which break on the worlds where their condition is false.
//!
//! - a run fails once it has executed [`PRIMITIVES_PER_CELL`]` * n * n` primitives.
//!
//! A run's trace is its initial state and the state after every primitive that changed it.
//!
//! ```
//! use tracesynth_robotball::{run, GridDomain, GridState};
//! let domain = GridDomain::new();
//! let fetch = domain.parse_tree("(WHILE(notAtRight, moveRight); grab)").unwrap();
//! let start = GridState { robot: (0, 2), ball: (3, 2), holds: false, size: 4 };
//! let trace = run(&domain, &fetch, &start);
//! assert_eq!(trace.len(), 5); // the start, three moves and the grab
//! assert!(trace.last().unwrap().holds);
//! ```

#![deny(missing_docs)]

pub mod abstraction;
pub mod continuous;
pub mod controller;
pub mod cursor;
mod dataset;
mod error;
mod generate;
mod grid_env;
pub mod physics;
pub mod render;
mod signature;
pub mod task;

pub use dataset::{
    grid_domain, GridDataset, GridHeldOut, GridProblem, GRID_DATASET_VERSION, GRID_DOMAIN,
};
pub use error::RobotBallError;
pub use generate::{
    carries, generate_grid, GridGenerator, MAX_GRID_GENERATED_SIZE, MAX_GRID_PER_DEPTH,
    MAX_GRID_WORLDS,
};
pub use grid_env::{
    primitive, program_actions, render_ascii, render_rgb, Episode, GridEnv, GridReward, GridStep,
    GridVecEnv, Sampler, GRID_CELL_PIXELS, MAX_GRID_ENVS, OBSERVATION_LEN as GRID_OBSERVATION_LEN,
};
pub use task::{Instance, ReadyTask, Task, TaskSet, WorldParams};

use std::fmt::Write;
use tracesynth_engine::{Contexts, Domain, Problem, Step, TraceSupport};
use tracesynth_grammar::{Grammar, NonterminalId, Program, RuleId};

/// A state of the grid world.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct GridState {
    /// The robot's cell, `(x, y)`.
    pub robot: (u8, u8),
    /// The ball's cell, `(x, y)`; the robot's while it holds the ball.
    pub ball: (u8, u8),
    /// Whether the robot holds the ball.
    pub holds: bool,
    /// The grid's side, `n`.
    pub size: u8,
}

/// A `WHILE` may run at most this many times the grid's side iterations; one more fails
/// the run.
pub const WHILE_CAP_PER_SIDE: usize = 4;

/// A run may execute at most this many times the grid's cells primitives (those that change
/// nothing included); one more fails the run. Without it nested loops could run `(4n)^k`
/// primitives.
pub const PRIMITIVES_PER_CELL: usize = 4;

/// The deepest nesting of `IF`s and `WHILE`s a program text may have; deeper text is a parse
/// error rather than a risk to the stack (every walk of a program tree recurses per level).
pub const MAX_GRID_NESTING: usize = 200;

/// The most operations a program text may have. A sequence is a chain of nested rules in the
/// tree (`(a; (b; ...))`), which printing, running and dropping a program follow one level
/// at a time, so a longer program is a parse error rather than a risk to the stack.
pub const MAX_GRID_STATEMENTS: usize = 1_024;

/// A run in progress: the state, the primitives it may still execute, and where it reports
/// changes.
struct Run<'a> {
    state: GridState,
    budget: usize,
    step: &'a mut dyn FnMut(&GridState),
}

/// The primitives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Primitive {
    /// `x + 1`.
    MoveRight,
    /// `y + 1`.
    MoveDown,
    /// `x - 1`.
    MoveLeft,
    /// `y - 1`.
    MoveUp,
    /// Put a held ball down.
    Drop,
    /// Take the ball from the robot's cell.
    Grab,
}

impl Primitive {
    /// All primitives, in the grammar's order.
    pub const ALL: [Primitive; 6] = [
        Primitive::MoveRight,
        Primitive::MoveDown,
        Primitive::MoveLeft,
        Primitive::MoveUp,
        Primitive::Drop,
        Primitive::Grab,
    ];

    /// The name in the DSL.
    pub fn name(self) -> &'static str {
        [
            "moveRight",
            "moveDown",
            "moveLeft",
            "moveUp",
            "drop",
            "grab",
        ][self as usize]
    }

    /// `state` after this primitive, as the module docs define it.
    pub fn apply(self, mut s: GridState) -> GridState {
        let last = s.size - 1;
        let (x, y) = s.robot;
        match self {
            Primitive::MoveRight if x < last => s.robot.0 += 1,
            Primitive::MoveDown if y < last => s.robot.1 += 1,
            Primitive::MoveLeft if x > 0 => s.robot.0 -= 1,
            Primitive::MoveUp if y > 0 => s.robot.1 -= 1,
            Primitive::Drop => s.holds = false,
            Primitive::Grab if s.ball == s.robot => s.holds = true,
            _ => {}
        }
        if s.holds {
            s.ball = s.robot;
        }
        s
    }
}

/// The conditions: `atTop`, `atBottom`, `atLeft`, `atRight` and their negations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Condition {
    /// 0 top, 1 bottom, 2 left, 3 right.
    pub edge: u8,
    /// `notAt...`.
    pub negated: bool,
}

impl Condition {
    /// All conditions, in the grammar's order.
    pub const ALL: [Condition; 8] = [
        Condition::at(0, false),
        Condition::at(1, false),
        Condition::at(2, false),
        Condition::at(3, false),
        Condition::at(0, true),
        Condition::at(1, true),
        Condition::at(2, true),
        Condition::at(3, true),
    ];

    const fn at(edge: u8, negated: bool) -> Condition {
        Condition { edge, negated }
    }

    /// The name in the DSL.
    pub fn name(self) -> &'static str {
        let names = [
            "atTop",
            "atBottom",
            "atLeft",
            "atRight",
            "notAtTop",
            "notAtBottom",
            "notAtLeft",
            "notAtRight",
        ];
        names[self.edge as usize + 4 * usize::from(self.negated)]
    }

    /// Whether it holds in `s`.
    pub fn holds(self, s: &GridState) -> bool {
        let (x, y) = s.robot;
        let last = s.size - 1;
        let at = [y == 0, y == last, x == 0, x == last][self.edge as usize];
        at != self.negated
    }
}

/// What a rule does.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    /// `Start`, `Sequence = Operation`, `Operation = ...`: its one child.
    Pass,
    /// `(Operation; Sequence)`.
    Seq,
    Prim(Primitive),
    If,
    While,
    Cond(Condition),
}

/// The grid domain: its grammar and interpreter, a [`Domain`] of the synthesis engine.
#[derive(Clone, Debug)]
pub struct GridDomain {
    grammar: Grammar,
    kinds: Vec<Kind>,
}

impl Default for GridDomain {
    fn default() -> Self {
        GridDomain::new()
    }
}

/// The grid DSL as a generic grammar (21 rules; see the module docs).
pub fn grid_grammar() -> Grammar {
    GridDomain::new().grammar
}

impl GridDomain {
    /// The domain with the grammar of the module docs.
    pub fn new() -> GridDomain {
        let mut g = Grammar::builder("robot-ball-grid", "Start");
        let start = g.nonterminal("Start");
        let seq = g.nonterminal("Sequence");
        let op = g.nonterminal("Operation");
        let tr = g.nonterminal("Transformation");
        let ctrl = g.nonterminal("ControlStatement");
        let cond = g.nonterminal("Condition");
        let mut kinds = vec![Kind::Pass];
        g.rule("Start", start, &[seq]);
        g.rule("Sequence=Operation", seq, &[op]);
        g.rule("Sequence=(Operation; Sequence)", seq, &[op, seq]);
        g.rule("Operation=Transformation", op, &[tr]);
        g.rule("Operation=ControlStatement", op, &[ctrl]);
        kinds.extend([Kind::Pass, Kind::Seq, Kind::Pass, Kind::Pass]);
        for p in Primitive::ALL {
            g.rule(p.name(), tr, &[]);
            kinds.push(Kind::Prim(p));
        }
        g.rule("IF", ctrl, &[cond, seq, seq]);
        g.rule("WHILE", ctrl, &[cond, seq]);
        kinds.extend([Kind::If, Kind::While]);
        for c in Condition::ALL {
            g.rule(c.name(), cond, &[]);
            kinds.push(Kind::Cond(c));
        }
        let grammar = g.build().expect("the grid grammar is productive");
        GridDomain { grammar, kinds }
    }

    fn kind(&self, rule: RuleId) -> Kind {
        self.kinds[rule.0 as usize]
    }

    /// A program's text: sequences as `(a; b; c)`, as the module docs write them.
    pub fn print(&self, program: &Program) -> String {
        let mut out = String::new();
        self.print_into(program, &mut out, false);
        out
    }

    fn print_into(&self, p: &Program, out: &mut String, in_seq: bool) {
        match self.kind(p.rule) {
            Kind::Pass => self.print_into(&p.children[0], out, in_seq),
            Kind::Seq => {
                if !in_seq {
                    out.push('(');
                }
                self.print_into(&p.children[0], out, false);
                out.push_str("; ");
                self.print_into(&p.children[1], out, true);
                if !in_seq {
                    out.push(')');
                }
            }
            Kind::Prim(prim) => out.push_str(prim.name()),
            Kind::Cond(c) => out.push_str(c.name()),
            Kind::If | Kind::While => {
                let name = if self.kind(p.rule) == Kind::If {
                    "IF"
                } else {
                    "WHILE"
                };
                let _ = write!(out, "{name}(");
                for (i, c) in p.children.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    self.print_into(c, out, false);
                }
                out.push(')');
            }
        }
    }

    /// The program tree of a text in the syntax [`GridDomain::print`] writes (a top-level
    /// sequence may omit its parentheses), with the position of the first error (a message
    /// of at most [`tracesynth_engine::MAX_MESSAGE_CHARS`], whatever the token it quotes).
    pub fn parse_tree(&self, text: &str) -> Result<Program, String> {
        self.parse_unbounded(text)
            .map_err(tracesynth_engine::bounded_message)
    }

    fn parse_unbounded(&self, text: &str) -> Result<Program, String> {
        let tokens = tokens(text);
        let mut parser = Parser {
            domain: self,
            tokens: &tokens,
            next: 0,
            depth: 0,
            statements: 0,
        };
        let ops = parser.sequence_items(true)?;
        if parser.next != tokens.len() {
            return Err(format!(
                "unexpected {:?} at token {}",
                tokens[parser.next],
                parser.next + 1
            ));
        }
        Ok(Program::new(self.rule("Start"), vec![self.sequence(ops)]))
    }

    fn rule(&self, name: &str) -> RuleId {
        let i = self
            .grammar
            .rules()
            .iter()
            .position(|r| r.name == name)
            .expect("a rule of the grid grammar");
        RuleId(i as u16)
    }

    /// A `Sequence` tree of operations, right-nested.
    fn sequence(&self, mut ops: Vec<Program>) -> Program {
        let last = ops.pop().expect("a sequence has an operation");
        let tail = Program::new(self.rule("Sequence=Operation"), vec![last]);
        ops.into_iter().rev().fold(tail, |rest, op| {
            Program::new(self.rule("Sequence=(Operation; Sequence)"), vec![op, rest])
        })
    }

    /// Runs `node` of `arena` from `state`, calling `step` after every change.
    /// Runs `node`; `false` when a `WHILE` ran past its cap or the run spent its `budget` of
    /// primitives (the run stops there).
    fn exec(&self, arena: &Arena, node: u32, run: &mut Run<'_>) -> bool {
        let n = &arena.nodes[node as usize];
        match self.kind(n.rule) {
            Kind::Pass => self.exec(arena, n.kids[0], run),
            Kind::Seq => self.exec(arena, n.kids[0], run) && self.exec(arena, n.kids[1], run),
            Kind::Prim(p) => {
                if run.budget == 0 {
                    return false;
                }
                run.budget -= 1;
                let next = p.apply(run.state);
                if next != run.state {
                    run.state = next;
                    (run.step)(&next);
                }
                true
            }
            Kind::If => {
                let branch = if self.test(arena, n.kids[0], &run.state) {
                    n.kids[1]
                } else {
                    n.kids[2]
                };
                self.exec(arena, branch, run)
            }
            Kind::While => {
                let cap = WHILE_CAP_PER_SIDE * usize::from(run.state.size);
                for _ in 0..cap {
                    if !self.test(arena, n.kids[0], &run.state) {
                        return true;
                    }
                    if !self.exec(arena, n.kids[1], run) {
                        return false;
                    }
                }
                !self.test(arena, n.kids[0], &run.state)
            }
            Kind::Cond(_) => true,
        }
    }

    fn test(&self, arena: &Arena, node: u32, state: &GridState) -> bool {
        match self.kind(arena.nodes[node as usize].rule) {
            Kind::Cond(c) => c.holds(state),
            _ => unreachable!("a Condition node"),
        }
    }
}

/// One compiled rule application: the rule and its children's nodes.
#[derive(Clone, Copy, Debug)]
struct Node {
    rule: RuleId,
    kids: [u32; 3],
}

/// Where the grid domain's compiled programs live: one node per rule application.
#[derive(Clone, Debug, Default)]
pub struct Arena {
    nodes: Vec<Node>,
}

impl Domain for GridDomain {
    type State = GridState;
    type Part = u32;
    type Arena = Arena;

    fn grammar(&self) -> &Grammar {
        &self.grammar
    }

    fn compose(&self, arena: &mut Arena, rule: RuleId, children: &[u32]) -> Option<u32> {
        let mut kids = [0; 3];
        kids[..children.len()].copy_from_slice(children);
        arena.nodes.push(Node { rule, kids });
        Some(arena.nodes.len() as u32 - 1)
    }

    fn run(
        &self,
        arena: &Arena,
        program: u32,
        input: &GridState,
        step: &mut dyn FnMut(&GridState),
    ) -> bool {
        let cells = usize::from(input.size) * usize::from(input.size);
        let mut run = Run {
            state: *input,
            budget: PRIMITIVES_PER_CELL * cells,
            step,
        };
        self.exec(arena, program, &mut run)
    }

    /// Sequences, operations and primitives run; conditions do not.
    fn runs(&self, nt: NonterminalId) -> bool {
        !self
            .grammar
            .rules_for(nt)
            .iter()
            .all(|&r| matches!(self.kind(r), Kind::Cond(_)))
    }

    fn prints_as_child(&self, rule: RuleId) -> bool {
        self.kind(rule) == Kind::Pass
    }

    fn reset(&self, arena: &mut Arena) {
        arena.nodes.clear();
    }

    fn trace_support(
        &self,
        problem: &Problem<GridState>,
        max_depth: usize,
    ) -> Option<TraceSupport> {
        self.support(problem, max_depth)
    }

    fn meaning(
        &self,
        _arena: &Arena,
        rule: RuleId,
        _part: u32,
        children: &[Option<&[Step]>],
        contexts: &Contexts<'_, GridState>,
        at: &[u32],
        track_work: bool,
        out: &mut [Step],
    ) -> bool {
        self.meaning_of(rule, children, contexts, at, track_work, out)
    }
}

/// A run of a program: its trace and whether it ended.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Execution {
    /// The start and every state a primitive changed, up to the end or the failure.
    pub trace: Vec<GridState>,
    /// `false` when a `WHILE` ran past its cap or the run past its primitive budget.
    pub finished: bool,
}

/// Runs `program` from `start` (see the module docs for the semantics).
pub fn execute(domain: &GridDomain, program: &Program, start: &GridState) -> Execution {
    let mut arena = Arena::default();
    let root =
        tracesynth_engine::compile(domain, &mut arena, program).expect("grid programs compile");
    let mut trace = vec![*start];
    let finished = domain.run(&arena, root, start, &mut |s| trace.push(*s));
    Execution { trace, finished }
}

/// The trace of `program` from `start` ([`execute`] without the outcome).
pub fn run(domain: &GridDomain, program: &Program, start: &GridState) -> Vec<GridState> {
    execute(domain, program, start).trace
}

fn tokens(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut word = String::new();
    for c in text.chars().chain([' ']) {
        if c.is_ascii_alphanumeric() {
            word.push(c);
            continue;
        }
        if !word.is_empty() {
            out.push(std::mem::take(&mut word));
        }
        if !c.is_whitespace() {
            out.push(c.to_string());
        }
    }
    out
}

struct Parser<'a> {
    domain: &'a GridDomain,
    tokens: &'a [String],
    next: usize,
    /// `IF`s and `WHILE`s open, bounded by [`MAX_GRID_NESTING`].
    depth: usize,
    /// Operations read so far, bounded by [`MAX_GRID_STATEMENTS`].
    statements: usize,
}

impl Parser<'_> {
    fn peek(&self) -> Option<&str> {
        self.tokens.get(self.next).map(String::as_str)
    }

    fn expect(&mut self, what: &str) -> Result<(), String> {
        match self.peek() {
            Some(t) if t == what => {
                self.next += 1;
                Ok(())
            }
            other => Err(format!(
                "expected {what:?} at token {}, found {other:?}",
                self.next + 1
            )),
        }
    }

    /// Operations separated by `;`; at the top level without parentheses.
    fn sequence_items(&mut self, top: bool) -> Result<Vec<Program>, String> {
        let parenthesised = self.peek() == Some("(");
        if parenthesised {
            self.next += 1;
        } else if !top {
            return Ok(vec![self.operation()?]);
        }
        let mut ops = vec![self.operation()?];
        while self.peek() == Some(";") {
            self.next += 1;
            ops.push(self.operation()?);
        }
        if parenthesised {
            self.expect(")")?;
        }
        Ok(ops)
    }

    fn seq(&mut self) -> Result<Program, String> {
        let ops = self.sequence_items(false)?;
        Ok(self.domain.sequence(ops))
    }

    fn operation(&mut self) -> Result<Program, String> {
        let d = self.domain;
        let word = self
            .peek()
            .ok_or("expected an operation, found the end")?
            .to_string();
        self.next += 1;
        self.statements += 1;
        if self.statements > MAX_GRID_STATEMENTS {
            return Err(format!(
                "at most {MAX_GRID_STATEMENTS} operations in a program, found more at token {}",
                self.next
            ));
        }
        if let Some(p) = Primitive::ALL.iter().find(|p| p.name() == word) {
            let leaf = Program::leaf(d.rule(p.name()));
            return Ok(Program::new(d.rule("Operation=Transformation"), vec![leaf]));
        }
        if matches!(word.as_str(), "IF" | "WHILE") && self.depth == MAX_GRID_NESTING {
            return Err(format!(
                "at most {MAX_GRID_NESTING} nested IFs and WHILEs, found more at token {}",
                self.next
            ));
        }
        self.depth += 1;
        let control = self.control(&word);
        self.depth -= 1;
        Ok(Program::new(
            d.rule("Operation=ControlStatement"),
            vec![control?],
        ))
    }

    /// The `IF` or `WHILE` whose name `word` was just read.
    fn control(&mut self, word: &str) -> Result<Program, String> {
        let d = self.domain;
        let control = match word {
            "IF" => {
                self.expect("(")?;
                let c = self.condition()?;
                self.expect(",")?;
                let then = self.seq()?;
                self.expect(",")?;
                let other = self.seq()?;
                self.expect(")")?;
                Program::new(d.rule("IF"), vec![c, then, other])
            }
            "WHILE" => {
                self.expect("(")?;
                let c = self.condition()?;
                self.expect(",")?;
                let body = self.seq()?;
                self.expect(")")?;
                Program::new(d.rule("WHILE"), vec![c, body])
            }
            _ => {
                return Err(format!(
                    "expected an operation at token {}, found {word:?}",
                    self.next
                ))
            }
        };
        Ok(control)
    }

    fn condition(&mut self) -> Result<Program, String> {
        let word = self
            .peek()
            .ok_or("expected a condition, found the end")?
            .to_string();
        let c = Condition::ALL
            .iter()
            .find(|c| c.name() == word)
            .ok_or_else(|| {
                format!(
                    "expected a condition at token {}, found {word:?}",
                    self.next + 1
                )
            })?;
        self.next += 1;
        Ok(Program::leaf(self.domain.rule(c.name())))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::SeedableRng;
    use tracesynth_engine::{run_config, Config, Example, Limits, MatchMode, Problem};

    fn state(robot: (u8, u8), ball: (u8, u8), size: u8) -> GridState {
        GridState {
            robot,
            ball,
            holds: false,
            size,
        }
    }

    #[test]
    fn the_semantics_of_the_module_docs() {
        let s = state((0, 0), (1, 0), 3);
        assert_eq!(Primitive::MoveLeft.apply(s), s, "off the grid: nothing");
        assert_eq!(Primitive::MoveUp.apply(s), s);
        assert_eq!(Primitive::Grab.apply(s), s, "away from the ball: nothing");
        assert_eq!(Primitive::Drop.apply(s), s, "holding nothing: nothing");
        let at = Primitive::MoveRight.apply(s);
        assert_eq!(at.robot, (1, 0));
        let held = Primitive::Grab.apply(at);
        assert!(held.holds);
        let carried = Primitive::MoveDown.apply(Primitive::MoveRight.apply(held));
        assert_eq!(
            (carried.robot, carried.ball),
            ((2, 1), (2, 1)),
            "the ball travels along"
        );
        let dropped = Primitive::Drop.apply(carried);
        assert!(!dropped.holds && dropped.ball == (2, 1));
        assert_eq!(
            Primitive::MoveLeft.apply(dropped).ball,
            (2, 1),
            "a dropped ball stays"
        );
        let corner = state((2, 2), (0, 0), 3);
        let names = |s: &GridState| {
            Condition::ALL
                .iter()
                .filter(|c| c.holds(s))
                .map(|c| c.name())
                .collect::<Vec<_>>()
        };
        assert_eq!(
            names(&corner),
            ["atBottom", "atRight", "notAtTop", "notAtLeft"]
        );
    }

    #[test]
    fn a_while_past_its_cap_fails_the_run() {
        let d = GridDomain::new();
        let spin = d.parse_tree("WHILE(atTop, (moveRight; moveLeft))").unwrap();
        let run = execute(&d, &spin, &state((0, 0), (2, 2), 3));
        assert!(!run.finished);
        assert_eq!(run.trace.len(), 1 + 2 * WHILE_CAP_PER_SIDE * 3);
        let stuck = d.parse_tree("(WHILE(notAtTop, moveRight); grab)").unwrap();
        let run = execute(&d, &stuck, &state((0, 2), (0, 2), 4));
        assert!(
            !run.finished,
            "stops by exhaustion, never reaching the grab"
        );
        assert_eq!(run.trace.last().unwrap().robot, (3, 2));
        assert!(!run.trace.last().unwrap().holds);
        let walk = d
            .parse_tree("WHILE(notAtLeft, (moveLeft; moveLeft))")
            .unwrap();
        let run = execute(&d, &walk, &state((3, 0), (0, 0), 4));
        assert!(run.finished, "ends within its cap, with moves at the wall");
        assert_eq!(run.trace.last().unwrap().robot, (0, 0));
    }

    #[test]
    fn a_run_past_its_primitive_budget_fails() {
        let d = GridDomain::new();
        let pace = "WHILE(notAtRight, (WHILE(notAtBottom, moveDown); WHILE(notAtTop, moveUp)))";
        let run = execute(&d, &d.parse_tree(pace).unwrap(), &state((0, 0), (3, 3), 4));
        assert!(!run.finished);
        assert_eq!(
            run.trace.len(),
            1 + PRIMITIVES_PER_CELL * 16,
            "every move changed the state"
        );
    }

    #[test]
    fn printing_and_parsing_round_trip() {
        let d = GridDomain::new();
        for text in [
            "moveRight",
            "(moveRight; grab)",
            "(WHILE(notAtRight, moveRight); grab; IF(atBottom, drop, (moveDown; drop)))",
        ] {
            let tree = d.parse_tree(text).unwrap();
            d.grammar().check(&tree).unwrap();
            assert_eq!(d.print(&tree), text);
        }
        assert_eq!(
            d.print(&d.parse_tree("moveUp; drop").unwrap()),
            "(moveUp; drop)"
        );
        assert!(d
            .parse_tree("WHILE(atTop moveRight)")
            .unwrap_err()
            .contains("expected \",\""));
        assert!(d.parse_tree("jump").unwrap_err().contains("\"jump\""));
    }

    proptest! {
        #[test]
        fn random_programs_print_parse_and_run_within_bounds(seed in any::<u64>(), x in 0u8..5, y in 0u8..5) {
            let d = GridDomain::new();
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let p = d.grammar().random_program(&mut rng, 7).unwrap();
            prop_assert_eq!(d.parse_tree(&d.print(&p)).unwrap(), p.clone());
            let start = state((x, y), (4 - x, y), 5);
            let trace = run(&d, &p, &start);
            for pair in trace.windows(2) {
                prop_assert_ne!(pair[0], pair[1], "only changes are recorded");
                let (a, b) = (pair[0], pair[1]);
                prop_assert!(a.robot.0.abs_diff(b.robot.0) + a.robot.1.abs_diff(b.robot.1) <= 1);
                prop_assert!(b.robot.0 < 5 && b.robot.1 < 5);
                prop_assert!(!b.holds || b.ball == b.robot);
            }
        }
    }

    #[test]
    fn the_engine_synthesizes_a_fetch_program_from_demonstrations() {
        let d = GridDomain::new();
        let reference = d
            .parse_tree("(WHILE(notAtRight, moveRight); grab)")
            .unwrap();
        let examples: Vec<Example<GridState>> = [(0, 1, 4), (1, 0, 5), (2, 3, 6)]
            .iter()
            .map(|&(x, y, n)| {
                let start = state((x, y), (n - 1, y), n);
                let trace = run(&d, &reference, &start);
                Example {
                    input: start,
                    output: *trace.last().unwrap(),
                    trace,
                }
            })
            .collect();
        let problem = Problem::new(examples.clone(), MatchMode::Exact);
        let limits = Limits {
            budget: 200_000,
            max_size: 14,
            ..Limits::default()
        };
        let result = run_config(
            &d,
            &problem,
            &Config::named("probe+traces+depth+keep").unwrap(),
            None,
            &limits,
        )
        .unwrap();
        let found = result.program.expect("solved");
        let fresh = state((0, 0), (6, 0), 7);
        assert_eq!(
            run(&d, &found, &fresh).last(),
            run(&d, &reference, &fresh).last(),
            "{}",
            d.print(&found)
        );
        for e in &examples {
            assert_eq!(run(&d, &found, &e.input), e.trace);
        }
    }
}

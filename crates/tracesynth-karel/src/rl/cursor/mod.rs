//! A Karel program run as a policy: one primitive action at a time, resumable between steps.
//!
//! A [`ProgramCursor`] walks a program's flat code ([`Op`]) with an explicit stack of frames.
//! Each [`ProgramCursor::next_action`] evaluates conditions on the world it is given and
//! returns the next primitive action; the caller applies it (for instance with the
//! interpreter's one-op run, as below) and passes the resulting world to the next call. Done
//! this way, the actions and the final world are those of [`run_in_place`](crate::run_in_place)
//! on the whole program: the same WHILE caps, the same event or API-call budget, the same WHILE
//! guard, the same end at a crash.
//!
//! ```
//! use tracesynth_karel::{parse, run_in_place, KarelGrammar, NoTrace, Op};
//! use tracesynth_karel::{Action::{Move, PutMarker}, ProgramCursor, Semantics, World};
//! let g = KarelGrammar::by_name("thesis").unwrap();
//! let code = parse("WHILE(frontIsClear, (putMarker; move))", &g).unwrap().compile();
//! let semantics = Semantics::thesis();
//! let mut world = World::from_ascii("#####\n#>..#\n#####\nbag: 5\n").unwrap();
//! let mut cursor = ProgramCursor::new(code, &semantics).unwrap();
//! let mut actions = Vec::new();
//! while let Some(action) = cursor.next_action(&world) {
//!     run_in_place(&[Op::Act(action)], &mut world, &semantics, &mut NoTrace);
//!     actions.push(action);
//! }
//! assert_eq!(actions, [PutMarker, Move, PutMarker, Move]);
//! assert!(cursor.finished());
//! assert_eq!(world.markers(), &[1, 1, 0]);
//! ```

use crate::language::ast::{Action, Cond};
use crate::language::code::Op;
use crate::language::error::KarelError;
use crate::language::guard::WhileGuard;
use crate::language::interp::{run_in_place, Crash, Observer, Outcome};
use crate::language::semantics::{BagRule, BlockedMove, Counting, FailureRule, Semantics};
use crate::language::world::World;
use std::ops::ControlFlow;

/// A program run as a policy: [`next_action`](Self::next_action) returns its next primitive
/// action in the world it is given, which the caller applies before asking for the next one.
/// The actions and the final world are those of a whole run of the interpreter
/// ([`run_in_place`](crate::run_in_place)) under the same semantics.
///
/// Under a crashing semantics ([`FailureRule::Crash`]), and under any semantics for a put onto
/// a cell holding 255 markers ([`Crash::MarkerOverflow`]), the interpreter ends the run at a
/// failing action. The cursor returns that action (the interpreter counts it as performed)
/// and is finished from then on; the caller's own application of the action is what reports
/// the crash, and the caller should stop there, as the interpreter does.
///
/// Under [`Counting::ApiCalls`] a `move` on the call past the budget does not advance: it
/// turns Karel around under [`BlockedMove::TurnAround`], or does nothing. The cursor returns
/// it as [`Action::Move`] and says so with [`move_turns_around`](Self::move_turns_around) or
/// [`move_stays`](Self::move_stays); a caller that applies it as a move would step where the
/// interpreter does not, so callers that hold the world apply actions with
/// [`perform`](Self::perform).
///
/// Steps allocate nothing, except under the WHILE guard ([`Semantics::while_guard`]), whose
/// records grow by a few dozen bytes per WHILE iteration and marker change (bounded by the
/// budget); otherwise the only memory is the frame stack (one frame per body being run),
/// which keeps its capacity across [`restart`](Self::restart).
#[derive(Clone, Debug)]
pub struct ProgramCursor {
    code: Vec<Op>,
    semantics: Semantics,
    /// Whether the budget counts API calls rather than events.
    api_calls: bool,
    /// The budget; `u64::MAX` (never reached) without one.
    max: u64,
    /// Events or API calls so far (counted whether or not there is a budget).
    events: u64,
    /// The bodies being run, innermost last; the program itself at the bottom.
    stack: Vec<Frame>,
    finished: bool,
    /// The last action returned is a move on the API call past the budget.
    last_move: bool,
    /// The WHILE guard's records, when the semantics has it; started at the first step.
    guard: Option<WhileGuard>,
    guard_started: bool,
}

/// A body being run: the ops `start..end`, of which `at` is the next statement.
#[derive(Clone, Copy, Debug)]
struct Frame {
    start: usize,
    at: usize,
    end: usize,
    kind: Kind,
}

/// What happens when a frame's body is done.
#[derive(Clone, Copy, Debug)]
enum Kind {
    /// The frame is popped (the program, an IF or IFELSE body).
    Block,
    /// The WHILE condition is tested again, unless `left` (the cap minus the iterations run)
    /// is 0.
    While { cond: Cond, left: u64 },
    /// An event, then the body again if `left` iterations remain.
    Repeat { left: u8 },
}

impl ProgramCursor {
    /// A cursor at the start of `code` (flat code, as [`KarelProgram::compile`] makes it).
    ///
    /// Errs for a semantics whose budget counts statement calls ([`Counting::StatementCalls`],
    /// the `karel` preset): only semantics without a budget or with an event or API-call
    /// budget ([`Counting::Events`], [`Counting::ApiCalls`]) are supported.
    ///
    /// [`KarelProgram::compile`]: crate::KarelProgram::compile
    pub fn new(code: Vec<Op>, semantics: &Semantics) -> Result<ProgramCursor, KarelError> {
        let max = match semantics.budget {
            None => u64::MAX,
            Some(b) if b.counting != Counting::StatementCalls => b.max,
            Some(_) => {
                return Err(KarelError::invalid(format!(
                    "a program cursor supports semantics with no budget, an event budget \
                     (Counting::Events) or an API-call budget (Counting::ApiCalls); the {:?} \
                     semantics counts statement calls (Counting::StatementCalls)",
                    semantics.name
                )))
            }
        };
        let mut cursor = ProgramCursor {
            code,
            semantics: semantics.clone(),
            api_calls: semantics
                .budget
                .is_some_and(|b| b.counting == Counting::ApiCalls),
            max,
            events: 0,
            stack: Vec::new(),
            finished: false,
            last_move: false,
            guard: semantics.while_guard.then(WhileGuard::default),
            guard_started: false,
        };
        cursor.restart();
        Ok(cursor)
    }

    /// The next primitive action the program performs in `world`, the state after the caller
    /// applied all the actions returned before; conditions are evaluated on `world`.
    ///
    /// `None` once the program has run to its end, hit its event budget, or performed an
    /// action that crashes; [`finished`](Self::finished) is then true and `None` is all it
    /// returns until [`restart`](Self::restart).
    ///
    /// Like the interpreter, it does not return for a WHILE that neither a cap nor a budget
    /// bounds and whose condition holds forever with an empty body.
    pub fn next_action(&mut self, world: &World) -> Option<Action> {
        if !self.guard_started {
            self.guard_started = true;
            if let Some(g) = self.guard.as_mut() {
                g.start(world);
            }
        }
        while !self.finished {
            let Some(&frame) = self.stack.last() else {
                self.finished = true;
                break;
            };
            if frame.at < frame.end {
                let op = self.code[frame.at];
                self.top().at += op.span();
                let body = frame.at + 1;
                match op {
                    Op::Act(action) => return Some(self.act(action, world)),
                    Op::If { cond, then } => {
                        if self.test(cond, world)? {
                            self.push(body, then as usize, Kind::Block);
                        }
                    }
                    Op::IfElse { cond, then, other } => {
                        if self.test(cond, world)? {
                            self.push(body, then as usize, Kind::Block);
                        } else {
                            self.push(body + then as usize, other as usize, Kind::Block);
                        }
                    }
                    Op::While { cond, body: len } => {
                        let cap = self.semantics.while_iterations(world.rows(), world.cols());
                        let left = cap.unwrap_or(u64::MAX);
                        self.push_loop(body, len as usize, Kind::While { cond, left });
                    }
                    Op::Repeat { times, body: len } => {
                        self.push_loop(body, len as usize, Kind::Repeat { left: times })
                    }
                }
            } else {
                match frame.kind {
                    Kind::Block => self.pop(),
                    Kind::While { cond, left } => {
                        if left > 0 && self.test(cond, world)? {
                            if self.repeated(frame.start - 1, world) {
                                self.finished = true;
                                return None;
                            }
                            self.again(Kind::While {
                                cond,
                                left: left - 1,
                            });
                        } else {
                            self.pop();
                        }
                    }
                    Kind::Repeat { left } => {
                        self.event()?;
                        if left > 0 {
                            self.again(Kind::Repeat { left: left - 1 });
                        } else {
                            self.pop();
                        }
                    }
                }
            }
        }
        None
    }

    /// Whether the run has ended: `next_action` returned `None`, or returned the action that
    /// ended the run (the one that used up the budget, or one that crashes). A program that
    /// runs to its end is only known to have ended at the next call, since conditions may
    /// still be tested after its last action.
    pub fn finished(&self) -> bool {
        self.finished
    }

    /// Whether the last action returned is a `move` that turns Karel around in place instead
    /// of advancing, wherever it faces: one on the API call past the budget under
    /// [`BlockedMove::TurnAround`] (see [`Counting::ApiCalls`]).
    pub fn move_turns_around(&self) -> bool {
        self.last_move && self.semantics.blocked_move == BlockedMove::TurnAround
    }

    /// Whether the last action returned is a `move` that does nothing, wherever it faces: one
    /// on the API call past the budget under [`BlockedMove::Fail`].
    pub fn move_stays(&self) -> bool {
        self.last_move && self.semantics.blocked_move == BlockedMove::Fail
    }

    /// Performs `action`, the one [`next_action`](Self::next_action) just returned, on `world`
    /// as the whole run performs it: as a one-action program under the cursor's semantics,
    /// except that a move the cursor says turns around or stays does that wherever Karel
    /// faces. Tells `observer` of a change and returns how the action ended (a crash ends the
    /// run, as in the interpreter).
    pub fn perform<O: Observer>(
        &self,
        action: Action,
        world: &mut World,
        observer: &mut O,
    ) -> Outcome {
        if self.move_stays() {
            return Outcome::Finished;
        }
        if self.move_turns_around() {
            world.set_direction(world.direction().left().left());
            return match observer.changed(world) {
                ControlFlow::Continue(()) => Outcome::Finished,
                ControlFlow::Break(()) => Outcome::TraceLimit,
            };
        }
        run_in_place(&[Op::Act(action)], world, &self.semantics, observer).outcome
    }

    /// Back to the start of the program, with the whole budget and, under the WHILE guard,
    /// no states seen (the next step's world is the new start).
    pub fn restart(&mut self) {
        self.stack.clear();
        self.push(0, self.code.len(), Kind::Block);
        self.events = 0;
        self.finished = false;
        self.last_move = false;
        self.guard_started = false;
    }

    fn top(&mut self) -> &mut Frame {
        self.stack.last_mut().expect("a frame")
    }

    /// Enters the body of `len` ops at `start`.
    fn push(&mut self, start: usize, len: usize, kind: Kind) {
        self.stack.push(Frame {
            start,
            at: start,
            end: start + len,
            kind,
        });
    }

    /// Enters a loop at its head: the next step tests whether to run the body.
    fn push_loop(&mut self, start: usize, len: usize, kind: Kind) {
        self.push(start, len, kind);
        let top = self.top();
        top.at = top.end;
    }

    /// Runs the top frame's body once more.
    fn again(&mut self, kind: Kind) {
        let top = self.top();
        top.at = top.start;
        top.kind = kind;
    }

    fn pop(&mut self) {
        self.stack.pop();
    }

    /// Counts an event; `None` (and the run over) when it uses up the budget. Under an
    /// API-call budget REPEATs are free: nothing is counted.
    fn event(&mut self) -> Option<()> {
        if self.api_calls {
            return Some(());
        }
        self.events += 1;
        if self.events >= self.max {
            self.finished = true;
            return None;
        }
        Some(())
    }

    /// Counts an API call; whether it is past the budget (the run then ends).
    fn api_call(&mut self) -> bool {
        self.events += 1;
        let over = self.events > self.max;
        self.finished |= over;
        over
    }

    /// Evaluates `cond`, an event or an API call; `None` when it uses up the budget.
    fn test(&mut self, cond: Cond, world: &World) -> Option<bool> {
        let holds = cond.holds(world);
        if self.api_calls {
            return (!self.api_call()).then_some(holds);
        }
        self.event()?;
        Some(holds)
    }

    /// Under the WHILE guard, whether the WHILE at op `node` saw `world`'s state before
    /// (recording it if not); `false` without the guard.
    fn repeated(&mut self, node: usize, world: &World) -> bool {
        self.guard.as_mut().is_some_and(|g| g.repeated(node, world))
    }

    /// Accounts for `action`, about to be applied to `world`: an event if it takes effect
    /// (an API call whatever it does), the end of the run if it crashes or is past the
    /// budget, nothing if it fails as a no-op.
    fn act(&mut self, action: Action, world: &World) -> Action {
        self.last_move = false;
        if self.api_calls && self.api_call() {
            self.last_move = action == Action::Move;
            return action;
        }
        match failure(action, world, &self.semantics) {
            None => {
                self.note_markers(action, world);
                let _ = self.event();
            }
            Some(crash) => {
                if self.semantics.failures == FailureRule::Crash || crash == Crash::MarkerOverflow {
                    self.finished = true;
                }
            }
        }
        action
    }

    /// Tells the guard of the marker change `action`, which will take effect in `world`,
    /// makes.
    fn note_markers(&mut self, action: Action, world: &World) {
        let delta = match action {
            Action::PickMarker => -1,
            Action::PutMarker => 1,
            _ => return,
        };
        let cell = world.hero_index();
        if let Some(g) = self.guard.as_mut() {
            g.changed(cell, world.markers()[cell], delta);
        }
    }
}

/// Why `action` cannot be carried out in `world` under `semantics`, if it cannot: the rules
/// of the interpreter's `Machine::act`, in its order of checks (the differential test below
/// keeps the two in step).
fn failure(action: Action, world: &World, semantics: &Semantics) -> Option<Crash> {
    let finite_bag = semantics.bag == BagRule::Finite;
    let here = world.markers()[world.hero_index()];
    let turn_around = semantics.blocked_move == BlockedMove::TurnAround;
    match action {
        Action::Move if !turn_around && world.open_neighbour(world.direction()).is_none() => {
            Some(Crash::MoveIntoWall)
        }
        Action::PickMarker if here == 0 => Some(Crash::PickFromEmptyCell),
        Action::PickMarker if finite_bag && world.bag() == u32::MAX => Some(Crash::BagFull),
        Action::PutMarker if finite_bag && world.bag() == 0 => Some(Crash::PutWithEmptyBag),
        Action::PutMarker if here == u8::MAX => Some(Crash::MarkerOverflow),
        Action::PutMarker if here >= semantics.marker_cap.unwrap_or(u8::MAX) => {
            Some(Crash::CellFull)
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests;

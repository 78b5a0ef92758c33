//! The machine that walks flat code: one statement call at a time, counting the budget the
//! semantics asks for, with counting and the WHILE guard compiled in or out
//! (const generics), so that the common run pays for nothing it does not use.

use crate::language::ast::{Action, Cond};
use crate::language::code::Op;
use crate::language::guard::WhileGuard;
use crate::language::interp::action::{perform, Rules};
use crate::language::interp::outcome::{Crash, Outcome, RunStats};
use crate::language::interp::trace::Observer;
use crate::language::semantics::{Counting, FailureRule, Semantics};
use crate::language::world::World;

/// What a run is given besides the world and the observer.
pub(super) struct Run<'a> {
    pub(super) code: &'a [Op],
    pub(super) semantics: &'a Semantics,
    /// Whether the budget counts events.
    pub(super) events: bool,
    pub(super) max: u64,
}

impl Run<'_> {
    /// The run, with statement-call counting (it costs a branch per statement), API-call
    /// counting and the WHILE guard each compiled in or out.
    pub(super) fn machine<O: Observer, const CALLS: bool, const API: bool, const GUARD: bool>(
        self,
        world: &mut World,
        observer: &mut O,
    ) -> RunStats {
        let semantics = self.semantics;
        let guard = GUARD.then(|| {
            let mut guard = WhileGuard::default();
            guard.start(world);
            guard
        });
        let mut m = Machine::<O, CALLS, API, GUARD> {
            while_cap: semantics
                .while_iterations(world.rows(), world.cols())
                .unwrap_or(u64::MAX),
            world,
            observer,
            crash: semantics.failures == FailureRule::Crash,
            rules: Rules::of(semantics),
            events: self.events,
            max: self.max,
            count: 0,
            actions: 0,
            checks: 0,
            code: self.code,
            guard,
        };
        m.finish(self.code)
    }
}

impl<O: Observer, const CALLS: bool, const API: bool, const GUARD: bool>
    Machine<'_, O, CALLS, API, GUARD>
{
    /// Runs `code`, the whole program, and says how the run went.
    fn finish(&mut self, code: &[Op]) -> RunStats {
        let result = self.call(|m| m.block(code));
        RunStats {
            outcome: match result {
                Ok(()) => Outcome::Finished,
                Err(Stop::Crash(c)) => Outcome::Crashed(c),
                Err(Stop::Limit(c)) => Outcome::Limit(c),
                Err(Stop::TraceFull) => Outcome::TraceLimit,
            },
            actions: self.actions,
            condition_checks: self.checks,
        }
    }
}

enum Stop {
    Crash(Crash),
    Limit(Counting),
    TraceFull,
}

type Step = Result<(), Stop>;

struct Machine<'a, O, const CALLS: bool, const API: bool, const GUARD: bool> {
    world: &'a mut World,
    observer: &'a mut O,
    crash: bool,
    rules: Rules,
    while_cap: u64,
    /// Counting events (Bunel et al., the thesis' safety bound).
    events: bool,
    max: u64,
    /// Statement calls returned, events or API calls so far.
    count: u64,
    actions: u64,
    checks: u64,
    /// The whole program, so that a WHILE is known by its op's index (the guard's key).
    code: &'a [Op],
    /// The WHILE guard's records (`Some` exactly when `GUARD`).
    guard: Option<WhileGuard>,
}

impl<O: Observer, const CALLS: bool, const API: bool, const GUARD: bool>
    Machine<'_, O, CALLS, API, GUARD>
{
    /// A statement call of PyPI `karel`: checked when it starts, counted when it returns.
    #[inline(always)]
    fn call(&mut self, f: impl FnOnce(&mut Self) -> Step) -> Step {
        if CALLS && self.count > self.max {
            return Err(Stop::Limit(Counting::StatementCalls));
        }
        f(self)?;
        self.count += u64::from(CALLS);
        Ok(())
    }

    /// One API call; whether it is past the budget.
    #[inline(always)]
    fn api_call(&mut self) -> bool {
        self.count += 1;
        self.count > self.max
    }

    #[inline(always)]
    fn event(&mut self) -> Step {
        if self.events {
            self.count += 1;
            if self.count >= self.max {
                return Err(Stop::Limit(Counting::Events));
            }
        }
        Ok(())
    }

    /// A block, as the right-nested sequence PyPI `karel` parses it into: each link of
    /// `(first; rest)` is two nested calls around `first` and `rest`. Walked as a loop, not
    /// by recursion, so long blocks need no stack: the links' calls are checked as they
    /// start and counted, all together, when the last statement returns.
    fn block(&mut self, code: &[Op]) -> Step {
        if code.is_empty() {
            return self.call(|_| Ok(())); // an empty body is one call, so empty WHILEs stop
        }
        let mut rest = code;
        let mut links = 0;
        loop {
            let (first, tail) = rest.split_at(rest[0].span());
            if tail.is_empty() {
                self.stmt(first)?;
                break;
            }
            if CALLS && self.count > self.max {
                return Err(Stop::Limit(Counting::StatementCalls));
            }
            self.stmt(first)?;
            links += 1;
            rest = tail;
        }
        if CALLS {
            self.count += 2 * links;
        }
        Ok(())
    }

    /// One statement: its op and its bodies.
    fn stmt(&mut self, code: &[Op]) -> Step {
        match code[0] {
            Op::Act(a) => self.call(|m| m.act(a)),
            _ => self.call(|m| m.call(|m| m.control(code))),
        }
    }

    fn control(&mut self, code: &[Op]) -> Step {
        let bodies = &code[1..];
        match code[0] {
            Op::Act(a) => self.act(a),
            Op::If { cond, then } => {
                if self.test(&cond)? {
                    self.block(&bodies[..then as usize])?;
                }
                Ok(())
            }
            Op::IfElse { cond, then, .. } => {
                let (then, other) = bodies.split_at(then as usize);
                if self.test(&cond)? {
                    self.block(then)
                } else {
                    self.block(other)
                }
            }
            Op::While { cond, .. } => {
                let mut iterations = 0;
                while iterations < self.while_cap && self.test(&cond)? {
                    if GUARD && self.repeated(code) {
                        return Err(Stop::Crash(Crash::RepeatedState));
                    }
                    self.block(bodies)?;
                    iterations += 1;
                }
                Ok(())
            }
            Op::Repeat { times, .. } => {
                for _ in 0..times {
                    self.event()?;
                    self.block(bodies)?;
                }
                self.event()
            }
        }
    }

    /// Whether the WHILE statement `code` (a slice of the program) has seen the current
    /// state before; records it if not.
    fn repeated(&mut self, code: &[Op]) -> bool {
        let node = (code.as_ptr() as usize - self.code.as_ptr() as usize) / size_of::<Op>();
        self.guard
            .as_mut()
            .is_some_and(|g| g.repeated(node, self.world))
    }

    #[inline]
    fn test(&mut self, c: &Cond) -> Result<bool, Stop> {
        self.checks += 1;
        let value = c.holds(self.world);
        if API && self.api_call() {
            return Err(Stop::Limit(Counting::ApiCalls));
        }
        self.event()?;
        Ok(value)
    }

    #[inline]
    fn fail(&self, crash: Crash) -> Step {
        if self.crash {
            Err(Stop::Crash(crash))
        } else {
            Ok(())
        }
    }

    /// Performs `action`. `ProgramCursor` predicts its failures by the same rules
    /// (`cursor::failure`): a change here belongs there too.
    #[inline]
    fn act(&mut self, action: Action) -> Step {
        self.actions += 1;
        if API && self.api_call() {
            return self.last_call(action);
        }
        let before = if GUARD {
            self.world.markers()[self.world.hero_index()]
        } else {
            0
        };
        match perform(self.world, action, &self.rules) {
            Ok(()) => {}
            Err(Crash::MarkerOverflow) => return Err(Stop::Crash(Crash::MarkerOverflow)),
            Err(crash) => return self.fail(crash),
        }
        if GUARD {
            self.note_markers(action, before);
        }
        if self.observer.changed(self.world).is_break() {
            return Err(Stop::TraceFull);
        }
        self.event()
    }

    /// Tells the guard of the marker change `action` made, if any, on a cell that held
    /// `before` markers.
    #[inline]
    fn note_markers(&mut self, action: Action, before: u8) {
        let delta = match action {
            Action::PickMarker => -1,
            Action::PutMarker => 1,
            _ => return,
        };
        let cell = self.world.hero_index();
        if let Some(g) = self.guard.as_mut() {
            g.changed(cell, before, delta);
        }
    }

    /// `action` on the API call past the budget ([`Counting::ApiCalls`]): it takes effect,
    /// except that a move only turns around (under [`BlockedMove::TurnAround`]) or does
    /// nothing, and the run ends.
    #[cold]
    fn last_call(&mut self, action: Action) -> Step {
        let limit = Err(Stop::Limit(Counting::ApiCalls));
        let changed = match action {
            Action::Move if self.rules.turn_around => {
                self.world
                    .set_direction(self.world.direction().left().left());
                true
            }
            Action::Move => false,
            _ => match perform(self.world, action, &self.rules) {
                Ok(()) => true,
                Err(Crash::MarkerOverflow) => return Err(Stop::Crash(Crash::MarkerOverflow)),
                Err(crash) => return self.fail(crash).and(limit),
            },
        };
        if changed && self.observer.changed(self.world).is_break() {
            return Err(Stop::TraceFull);
        }
        limit
    }
}

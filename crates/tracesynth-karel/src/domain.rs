//! Karel as a [`tracesynth_engine::Domain`]: the engine searches a Karel grammar and runs its
//! candidates under a semantics preset.

use crate::ast::KarelProgram;
use crate::grammar::KarelGrammar;
use crate::interp::{run_in_place, Observer, Outcome};
use crate::semantics::Semantics;
use crate::world::World;
use std::cell::RefCell;
use tracesynth_engine::Domain;
use tracesynth_grammar::{Grammar, Program};

/// A Karel grammar and the semantics its candidates run under.
///
/// A candidate has an output only when its run finishes: a crash or a reached budget leaves
/// no output, so such a candidate never solves a problem. Runs reuse a per-thread scratch
/// world, so a step callback must not itself run a Karel candidate.
#[derive(Clone, Debug)]
pub struct KarelDomain {
    /// The grammar the engine enumerates.
    pub grammar: KarelGrammar,
    /// The semantics candidates run under.
    pub semantics: Semantics,
}

thread_local! {
    /// The world candidates run in, reset from each example's input: runs allocate nothing
    /// once it has grown to the largest world seen on this thread.
    static SCRATCH: RefCell<Option<World>> = const { RefCell::new(None) };
}

/// Forwards each snapshot to the engine's step callback.
struct Steps<'a>(&'a mut dyn FnMut(&World));

impl Observer for Steps<'_> {
    fn changed(&mut self, world: &World) {
        (self.0)(world)
    }
}

impl Domain for KarelDomain {
    type State = World;
    type Compiled = KarelProgram;

    fn grammar(&self) -> &Grammar {
        self.grammar.grammar()
    }

    fn compile(&self, program: &Program) -> Option<KarelProgram> {
        self.grammar.from_tree(program).ok()
    }

    fn run(&self, program: &KarelProgram, input: &World, step: &mut dyn FnMut(&World)) -> bool {
        SCRATCH.with(|scratch| {
            let mut scratch = scratch.borrow_mut();
            let world = scratch.get_or_insert_with(|| input.clone());
            world.clone_from(input);
            let stats = run_in_place(program, world, &self.semantics, &mut Steps(step));
            stats.outcome == Outcome::Finished
        })
    }
}

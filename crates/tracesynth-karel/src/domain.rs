//! Karel as a [`tracesynth_engine::Domain`]: the engine searches a Karel grammar and runs its
//! candidates under a semantics preset.

use crate::ast::KarelProgram;
use crate::grammar::KarelGrammar;
use crate::interp::{run_in_place, Observer, Outcome};
use crate::semantics::Semantics;
use crate::world::World;
use tracesynth_engine::Domain;
use tracesynth_grammar::{Grammar, Program};

/// A Karel grammar and the semantics its candidates run under.
///
/// A candidate has an output only when its run finishes: a crash or a reached budget leaves
/// no output, so such a candidate never solves a problem.
#[derive(Clone, Debug)]
pub struct KarelDomain {
    /// The grammar the engine enumerates.
    pub grammar: KarelGrammar,
    /// The semantics candidates run under.
    pub semantics: Semantics,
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

    fn run(
        &self,
        program: &KarelProgram,
        input: &World,
        step: &mut dyn FnMut(&World),
    ) -> Option<World> {
        let mut world = input.clone();
        let stats = run_in_place(program, &mut world, &self.semantics, &mut Steps(step));
        (stats.outcome == Outcome::Finished).then_some(world)
    }
}

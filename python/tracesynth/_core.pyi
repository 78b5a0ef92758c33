"""Type stubs of `tracesynth._core`, the compiled binding (crates/tracesynth-py).

One flat namespace, as the extension registers it. Integer arguments take any `int` (a value
out of range is a `ValueError` naming the argument), text arguments any `str`, paths any
`str | os.PathLike`. Grid states are dicts: `robot` and `ball` as `(x, y)`, `holds`, `size`.
`tests/test_stubs.py` and `python -m mypy.stubtest tracesynth._core` keep this file true.
"""

import os
from collections.abc import Callable, Sequence
from typing import Any, ClassVar, Generic, Literal, TypeVar, final

import numpy as np
import numpy.typing as npt

__version__: str
MAX_TRACE_BYTES: int
LEAPS_TASK_NAMES: list[str]

_Path = str | os.PathLike[str]
# A bench run's progress display, called with (done, total, solved) (a generator's, with
# (found, total, attempts)), and an executor, called with the units a results file lacks and
# its writer.
_Progress = Callable[[int, int, int], object]
_Executor = Callable[[list[BenchUnit], ResultsWriter], object]
_State = dict[str, Any]
_Grid = npt.ArrayLike
_Config = str | dict[str, Any] | None
_Equivalence = bool | str | None
_Match = str
_Stats = dict[str, Any]
_Buffers = tuple[npt.NDArray[Any], npt.NDArray[Any], npt.NDArray[np.bool_], npt.NDArray[np.bool_]]
_Info = tuple[npt.NDArray[np.int64], npt.NDArray[np.bool_]]
_Episode = tuple[float, int, bool]

# Karel: worlds, programs, runs

@final
class World:
    """A Karel world: interior walls, markers per cell, the hero and its marker bag.

    `rows` and `cols` count interior cells; the border walls are always there and are not
    in `walls`. Row 0 is the top and North is up.
    """

    def __new__(
        cls,
        rows: int,
        cols: int,
        *,
        walls: _Grid | None = None,
        markers: _Grid | None = None,
        hero: tuple[int, int] = (0, 0),
        direction: str = "E",
        bag: int = 0,
    ) -> World: ...
    @staticmethod
    def from_ascii(text: str) -> World:
        """Reads the ASCII format (`#` wall, `.` empty, `o` a marker, `^ > v <` the hero)."""
    @staticmethod
    def random(
        rows: int = 6,
        cols: int = 6,
        wall_prob: float = 0.1,
        markers: tuple[int, int] = (1, 5),
        seed: int = 0,
    ) -> World:
        """A seeded random world; hero and markers never on walls."""
    @staticmethod
    def from_json(text: str) -> World:
        """Reads the JSON form written by `to_json`."""
    @staticmethod
    def from_observation(tensor: npt.NDArray[Any]) -> World:
        """The world an observation tensor `(16 or 17, rows + 2, cols + 2)` shows."""
    def to_json(self) -> str:
        """The world as JSON."""
    def to_ascii(self) -> str:
        """The world in the ASCII format; `World.from_ascii(w.to_ascii()) == w`."""
    def observation(self, semantics: str = "thesis") -> npt.NDArray[np.uint8]:
        """The observation tensor, `uint8` of shape `(C, rows + 2, cols + 2)`."""
    def with_bag(self, bag: int) -> World:
        """The same world with `bag` markers in the hero's bag."""
    @property
    def rows(self) -> int:
        """Interior rows."""
    @property
    def cols(self) -> int:
        """Interior columns."""
    @property
    def hero(self) -> tuple[int, int]:
        """The hero's `(row, col)`."""
    @property
    def direction(self) -> str:
        """The hero's direction: `"N"`, `"E"`, `"S"` or `"W"`."""
    @property
    def bag(self) -> int:
        """Markers in the bag."""
    @property
    def walls(self) -> npt.NDArray[np.bool_]:
        """Interior walls, a new `bool` array of shape `(rows, cols)`."""
    @property
    def markers(self) -> npt.NDArray[np.uint8]:
        """Markers per interior cell, a new `uint8` array of shape `(rows, cols)`."""
    def __eq__(self, other: object, /) -> bool: ...
    def __hash__(self) -> int: ...
    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]: ...

@final
class Program:
    """A Karel program of a named grammar. `str(p)` is the thesis syntax."""

    @property
    def grammar(self) -> str:
        """The name of the grammar the program was parsed in."""
    def to_tokens(self) -> str:
        """The program in the token syntax of the `karel` packages (`DEF run m( ... m)`)."""
    @property
    def size(self) -> int:
        """Number of nodes of the program's grammar tree."""
    @property
    def depth(self) -> int:
        """Nodes on the longest root-to-leaf path of the program's grammar tree."""
    def __eq__(self, other: object, /) -> bool: ...
    def __hash__(self) -> int: ...
    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]: ...

@final
class Execution:
    """The result of `run`: the final world, the trace, the outcome and the counts."""

    @staticmethod
    def _from_json(text: str) -> Execution: ...
    @property
    def final(self) -> World:
        """The world when the run ended."""
    @property
    def trace(self) -> list[World]:
        """The initial world, then a snapshot after every action that changed the world."""
    @property
    def outcome(self) -> Literal["finished", "crashed", "limit"]:
        """`"finished"`, `"crashed"` or `"limit"` (the semantics' budget or the trace bound)."""
    @property
    def reason(self) -> str | None:
        """Why the run crashed or hit a limit (`None` when it finished)."""
    @property
    def actions(self) -> int:
        """Primitive actions executed, failed ones included."""
    @property
    def condition_checks(self) -> int:
        """Conditions evaluated."""
    def __eq__(self, other: object, /) -> bool: ...
    __hash__: ClassVar[None]  # type: ignore[assignment]
    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]: ...

def parse(text: str, grammar: str = "thesis") -> Program:
    """Parses a program in the thesis or the token syntax and checks it against `grammar`."""

def run(
    program: Program,
    world: World,
    semantics: str = "thesis",
    trace: bool = True,
    max_trace_bytes: int | None = None,
) -> Execution:
    """Runs `program` on `world` under a semantics preset; the input world is not changed."""

def snapshot_bytes(world: World) -> int:
    """The bytes one snapshot of `world` counts against `max_trace_bytes`."""

def random_program(grammar: str = "thesis", max_depth: int = 8, seed: int = 0) -> Program:
    """A seeded random program of the grammar of depth at most `max_depth`."""

# Synthesis

@final
class Problem:
    """A synthesis problem over Karel worlds: demonstrations and how a program must match."""

    def __new__(
        cls,
        examples: Sequence[tuple[World, Sequence[World], World]],
        grammar: str = "thesis",
        semantics: str = "thesis",
        match: _Match = "exact",
    ) -> Problem: ...
    @property
    def grammar(self) -> str:
        """The grammar programs are searched in."""
    @property
    def semantics(self) -> str:
        """The semantics candidates run under."""
    @staticmethod
    def _from_json(grammar: str, semantics: str, problem: str) -> Problem: ...
    def __len__(self) -> int: ...
    def __eq__(self, other: object, /) -> bool: ...
    __hash__: ClassVar[None]  # type: ignore[assignment]
    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]: ...

@final
class SynthesisResult:
    """The result of `synthesize`: whether it solved the problem, the program, the stats."""

    @property
    def solved(self) -> bool:
        """Whether a program matching every example was found."""
    @property
    def program(self) -> Program | None:
        """The program found, or `None`."""
    @property
    def stats(self) -> _Stats:
        """`enumerated`, `equivalent`, `pruned`, `resets`, `best_fit`, `seconds`, `stop`,
        `cost` and the `config` that ran."""
    @staticmethod
    def _from_parts(program: Program | None, stats: _Stats) -> SynthesisResult: ...
    def __eq__(self, other: object, /) -> bool: ...
    __hash__: ClassVar[None]  # type: ignore[assignment]
    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]: ...

def synthesize(
    problem: Problem | BenchmarkProblem,
    config: _Config = None,
    budget: int = 100000,
    max_depth: int = 8,
    max_size: int = 40,
    time_limit: float | None = None,
    beam: int | None = None,
    tie_seed: int | None = None,
    equivalence: _Equivalence = None,
    prior: PriorCounts | Sequence[str] | None = None,
) -> SynthesisResult:
    """Searches for a program that reproduces the problem's demonstrations (GIL released)."""

def configs() -> list[str]:
    """The names of the configurations `synthesize` accepts."""

# What every domain's datasets and their problems share. The bases are the stub's only: at
# runtime each class stands alone, its shared methods written once by the binding's
# dataset_class! and problem_class!.

_P = TypeVar("_P")

class _ProblemSet(Generic[_P]):
    def to_json(self) -> str:
        """The dataset as JSON."""
    def save(self, path: _Path) -> None:
        """Writes the dataset atomically (a temporary file, then a rename)."""
    @property
    def generator(self) -> dict[str, Any] | None:
        """The generator parameters that made the set, or `None`."""
    @property
    def ids(self) -> list[str]:
        """The problems' ids, in order."""
    def __len__(self) -> int: ...
    def __getitem__(self, key: int | str, /) -> _P: ...
    def __eq__(self, other: object, /) -> bool: ...
    __hash__: ClassVar[None]  # type: ignore[assignment]
    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]: ...

class _SetProblem:
    @property
    def id(self) -> str:
        """The problem's id, unique in its dataset."""
    @property
    def depth(self) -> int:
        """The reference program's depth."""
    def __eq__(self, other: object, /) -> bool: ...
    __hash__: ClassVar[None]  # type: ignore[assignment]
    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]: ...

# Karel benchmark datasets

@final
class Dataset(_ProblemSet[BenchmarkProblem]):
    """A set of Karel benchmark problems (`envs/karel/dataset.schema.json`)."""

    SHIPPED: ClassVar[list[str]]
    VERSION: ClassVar[int]
    @staticmethod
    def generate(
        *,
        depths: Sequence[int] = [6, 7, 8],
        per_depth: int = 50,
        worlds: int = 5,
        held_out: int = 5,
        rows: int = 6,
        cols: int = 6,
        wall_prob: float = 0.1,
        markers: tuple[int, int] = (1, 5),
        bag: int = 0,
        actions: Sequence[int] = [3, 4, 5, 6],
        pick_then_drop: bool = True,
        fill_without_pick_then_drop: bool = True,
        max_size: int = 12,
        seed: int = 0,
        max_attempts: int = 2000000,
        grammar: str = "thesis",
        semantics: str = "thesis",
        progress: bool | _Progress = False,
    ) -> Dataset:
        """Generates a dataset with the thesis' generator; the defaults make the standard set."""
    @staticmethod
    def standard() -> Dataset:
        """The standard set shipped with tracesynth (`envs/karel/benchmark.json`)."""
    @staticmethod
    def thesis() -> Dataset:
        """The thesis' own problem set (`envs/karel/thesis-benchmark.json`)."""
    @staticmethod
    def named(name: str) -> Dataset:
        """A shipped set by name: one of `Dataset.SHIPPED`."""
    @staticmethod
    def load(path: _Path) -> Dataset:
        """Reads and validates a dataset file."""
    @staticmethod
    def from_json(text: str) -> Dataset:
        """Reads and validates a dataset from its JSON text."""
    @property
    def source(self) -> dict[str, Any] | None:
        """Where a set converted from elsewhere comes from, or `None`."""

@final
class BenchmarkProblem(_SetProblem):
    """One benchmark problem: demonstrations of a reference program, and held-out worlds."""

    @property
    def program(self) -> Program:
        """The reference program."""
    @property
    def grammar(self) -> str:
        """The grammar's name."""
    @property
    def semantics(self) -> str:
        """The semantics preset's name."""
    @property
    def examples(self) -> list[tuple[World, list[World], World]]:
        """The demonstrations: `(input, trace, output)` triples of worlds."""
    @property
    def held_out(self) -> list[tuple[World, World]]:
        """The held-out worlds with the reference output on each."""
    def problem(self, match: _Match = "exact") -> Problem:
        """The synthesis problem of its demonstrations."""
    def transfer(self, program: Program) -> float | None:
        """The fraction of held-out worlds on which `program` ends in the reference output."""
    @staticmethod
    def _from_json(text: str) -> BenchmarkProblem: ...

def bench(
    dataset: Dataset,
    configs: Sequence[str | dict[str, Any]],
    out: _Path,
    *,
    budget: int = 100000,
    max_depth: int = 8,
    max_size: int = 12,
    time_limit: float | None = None,
    beam: int | None = None,
    tie_seed: int | None = None,
    cycle: int | None = None,
    max_states: int | None = None,
    equivalence: _Equivalence = None,
    prior: str | None = None,
    prior_samples: _Path | None = None,
    stand_in_samples: int = 20,
    stand_in_rate: float = 0.2,
    seed: int = 0,
    shard: str | None = None,
    problems: Sequence[str] | None = None,
    executor: _Executor | None = None,
    progress: bool | _Progress = True,
) -> list[dict[str, Any]]:
    """Runs configurations over a dataset, resuming from `out`; returns every row of `out`."""

# HYSYNTH priors

@final
class PriorCounts:
    """Rule counts per node depth for the HYSYNTH rows (row `d` for node depth `d + 1`)."""

    def __new__(cls, rows: Sequence[Sequence[float]], grammar: str = "thesis") -> PriorCounts: ...
    @property
    def grammar(self) -> str:
        """The grammar the counts are over."""
    @property
    def rules(self) -> list[str]:
        """The names of the grammar's rules, in count order."""
    @property
    def rows(self) -> list[list[float]]:
        """The counts, row `d` for node depth `d + 1`."""
    @property
    def answers(self) -> int:
        """How many answers were read (0 for counts given directly)."""
    @property
    def parsed(self) -> int:
        """How many of them held a program of the grammar."""
    @property
    def parse_rate(self) -> float:
        """`parsed / answers` (0 without answers)."""
    @staticmethod
    def _from_parts(
        rows: Sequence[Sequence[float]],
        grammar: str,
        rules: Sequence[str],
        answers: int,
        parsed: int,
    ) -> PriorCounts: ...
    def __eq__(self, other: object, /) -> bool: ...
    __hash__: ClassVar[None]  # type: ignore[assignment]
    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]: ...

def read_answer(text: str, grammar: str = "thesis") -> Program | None:
    """The program in an LLM answer, or `None` when it holds none of the grammar."""

def count_answers(answers: Sequence[str], grammar: str = "thesis") -> PriorCounts:
    """Counts the rules of LLM answers per depth."""

def prior_counts(dataset: Dataset | SygusSet, samples: _Path) -> list[tuple[str, PriorCounts]]:
    """The counts of every problem of `dataset` that a samples file has answers for."""

def grammar_cfg(grammar: str) -> str:
    """The grammar as the CFG block of the thesis' prompt (Appendix A.1)."""

# Karel envs

def task_json(name: str) -> str:
    """The task `name` as JSON (a shipped task, or `bench:<problem id>`)."""

def task_names() -> tuple[list[str], str]:
    """The shipped tasks' names and the default one."""

@final
class KarelEnvCore:
    """One Karel env of a task."""

    IDLE_ACTION: ClassVar[int]
    IDLE_HINT: ClassVar[str]
    MAX_CELL_PIXELS: ClassVar[int]
    MAX_FRAME_BYTES: ClassVar[int]
    MAX_SIDE: ClassVar[int]
    def __new__(
        cls, name: str, task_json: str, canvas: tuple[int, int] | None = None
    ) -> KarelEnvCore: ...
    @property
    def observation_shape(self) -> tuple[int, int, int]:
        """`(channels, rows + 2, cols + 2)` of the canvas."""
    @property
    def max_steps(self) -> int:
        """The task's step limit."""
    @property
    def steps(self) -> int:
        """Steps taken in the episode."""
    @property
    def crashed(self) -> bool:
        """Whether the last action crashed (only under a crashing semantics)."""
    @property
    def succeeded(self) -> bool:
        """Whether the last step, if it terminated the episode, did so by success."""
    def reset(self, seed: int) -> npt.NDArray[np.uint8]:
        """Starts the episode of `seed`; returns its first observation."""
    def reset_world(self, world: World, seed: int) -> npt.NDArray[np.uint8]:
        """Starts an episode in `world`; returns its first observation."""
    def step(self, action: int) -> tuple[npt.NDArray[np.uint8], float, bool, bool]:
        """Performs action `0..5`, or idles for 5; `(observation, reward, terminated,
        truncated)`."""
    def observation(self) -> npt.NDArray[np.uint8]:
        """The current observation, a new array."""
    def world(self) -> World:
        """The world now."""
    def goal(self) -> World:
        """The episode's goal."""
    def render_rgb(self, cell: int = 32) -> npt.NDArray[np.uint8]:
        """The world drawn as RGB, `(height, width, 3)` uint8."""

@final
class KarelVecEnvCore:
    """`n` Karel envs stepped together in Rust, writing into arrays the core owns."""

    MAX_ENVS: ClassVar[int]
    MAX_OBSERVATION_BYTES: ClassVar[int]
    def __new__(
        cls,
        name: str,
        task_json: str,
        n: int,
        canvas: tuple[int, int] | None = None,
        idle_action: bool = False,
    ) -> KarelVecEnvCore: ...
    def buffers(self) -> _Buffers:
        """The buffers: `(obs, rewards, terminated, truncated)`."""
    def info(self) -> _Info:
        """The info arrays, `(steps, flags)`."""
    def reset(self, seeds: Sequence[int | None]) -> None:
        """New episodes everywhere; writes `obs` and the info arrays."""
    def step(self, actions: npt.NDArray[np.int64]) -> None:
        """Steps every env with its action, next-step autoreset (GIL released)."""
    def reset_ended(self) -> int:
        """Resets the envs whose episode ended on the last step; returns how many."""
    def world(self, i: int) -> World:
        """The world of env `i`."""
    def goal(self, i: int) -> World:
        """The goal of env `i`'s episode."""

@final
class ProgramPolicyCore:
    """A program run as a policy, one primitive per env step, for a batch of envs."""

    def __new__(
        cls, program: Program, semantics: str = "thesis", on_end: str = "idle"
    ) -> ProgramPolicyCore: ...
    def act(
        self, obs: npt.NDArray[np.uint8], episode_start: Sequence[bool] | None = None
    ) -> list[int]:
        """The action of each env for a batch of observations `(N, C, H, W)`."""
    @property
    def finished(self) -> list[bool]:
        """Per env: whether its program has finished since its episode began."""
    def reset(self) -> None:
        """Every env begins the program anew."""

# LEAPS tasks

def leaps_evaluate(
    task: str, program: str, seeds: Sequence[int], size: tuple[int, int] | None = None
) -> tuple[float, list[_Episode]]:
    """`(mean, [(return, actions, terminated), ...])` of `program` on a LEAPS task's seeds."""

def leaps_published() -> str:
    """The published per-task returns on the LEAPS / KAREL-HARD tasks, as JSON text."""

@final
class LeapsRandomState:
    """numpy's legacy `RandomState(seed)` for the calls the LEAPS tasks make."""

    def __new__(cls, seed: int) -> LeapsRandomState: ...
    def randint(self, low: int, high: int) -> int:
        """A uniform integer in `low..high`."""
    def shuffled(self, n: int) -> list[int]:
        """`list(range(n))` shuffled as numpy's `shuffle` shuffles a list."""

# Robot and ball: grid datasets

@final
class GridDataset(_ProblemSet[GridProblem]):
    """A set of robot-and-ball grid problems (`envs/robotball/grid-dataset.schema.json`)."""

    @staticmethod
    def generate(
        *,
        depths: Sequence[int] = [7, 8, 9],
        per_depth: int = 50,
        worlds: int = 5,
        held_out: int = 5,
        sizes: tuple[int, int] = (4, 8),
        max_actions: int = 20,
        carry: bool = True,
        max_size: int = 18,
        seed: int = 0,
        max_attempts: int = 2000000,
        progress: bool | _Progress = False,
    ) -> GridDataset:
        """Generates a dataset; the defaults make the shipped standard set."""
    @staticmethod
    def standard() -> GridDataset:
        """The standard set shipped with tracesynth (`envs/robotball/grid-benchmark.json`)."""
    @staticmethod
    def load(path: _Path) -> GridDataset:
        """Reads and validates a dataset file."""
    @staticmethod
    def from_json(text: str) -> GridDataset:
        """Reads and validates a dataset from its JSON text."""

@final
class GridProblem(_SetProblem):
    """One grid problem: demonstrations of a reference program, and held-out worlds."""

    @property
    def program(self) -> str:
        """The reference program's text in the grid DSL."""
    @property
    def examples(self) -> list[tuple[_State, list[_State], _State]]:
        """The demonstrations: `(input, trace, output)` triples of state dicts."""
    @property
    def held_out(self) -> list[tuple[_State, _State]]:
        """The held-out worlds with the reference output on each."""
    def transfer(self, program: str) -> float | None:
        """The fraction of held-out worlds on which `program` ends in the reference output."""
    @staticmethod
    def _from_json(text: str) -> GridProblem: ...

def grid_bench(
    dataset: GridDataset,
    configs: Sequence[str | dict[str, Any]],
    out: _Path,
    *,
    budget: int = 100000,
    max_depth: int = 9,
    max_size: int = 18,
    time_limit: float | None = None,
    beam: int | None = None,
    tie_seed: int | None = None,
    cycle: int | None = None,
    max_states: int | None = None,
    equivalence: _Equivalence = None,
    prior: str | None = None,
    prior_samples: _Path | None = None,
    stand_in_samples: int = 20,
    stand_in_rate: float = 0.2,
    seed: int = 0,
    shard: str | None = None,
    problems: Sequence[str] | None = None,
    executor: _Executor | None = None,
    progress: bool | _Progress = True,
) -> list[dict[str, Any]]:
    """Runs configurations over a grid dataset, resuming from `out`; returns every row."""

# SyGuS string programming by example

_SygusValue = str | int | bool

@final
class SygusSet:
    """SyGuS problems under one semantics: the 100 of the 2019 PBE strings track, or `.sl` files."""

    @staticmethod
    def euphony(semantics: str = "smtlib") -> SygusSet:
        """The thesis' 100 SyGuS problems under `semantics` (`"smtlib"` or `"thesis"`)."""
    @staticmethod
    def load(path: _Path, semantics: str = "smtlib") -> SygusSet:
        """The problems of the `.sl` files of a folder, sorted by id."""
    @staticmethod
    def _from_sources(sources: Sequence[tuple[str, str]], semantics: str) -> SygusSet: ...
    @property
    def semantics(self) -> str:
        """The semantics of the set's problems."""
    @property
    def ids(self) -> list[str]:
        """The problems' ids, in order."""
    def __len__(self) -> int: ...
    def __getitem__(self, key: int | str, /) -> SygusProblem: ...
    def __eq__(self, other: object, /) -> bool: ...
    __hash__: ClassVar[None]  # type: ignore[assignment]
    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]: ...

@final
class SygusProblem:
    """A SyGuS programming-by-example problem: a function, its grammar and its examples."""

    @staticmethod
    def from_sl(text: str, id: str, semantics: str = "smtlib") -> SygusProblem:
        """Reads a problem from its SyGuS-IF text."""
    @property
    def id(self) -> str:
        """The problem's id: its file's name without `.sl`."""
    @property
    def function(self) -> str:
        """The name of the function to synthesize."""
    @property
    def params(self) -> list[tuple[str, str]]:
        """The function's parameters: `(name, sort)` pairs."""
    @property
    def sort(self) -> str:
        """The function's return sort: `String`, `Int` or `Bool`."""
    @property
    def semantics(self) -> str:
        """The semantics its terms are evaluated under."""
    @property
    def examples(self) -> list[tuple[list[_SygusValue], _SygusValue]]:
        """The examples: `(inputs, output)` pairs."""
    @property
    def source(self) -> str:
        """The SyGuS-IF text the problem was read from."""
    @property
    def grammar_text(self) -> str:
        """The `synth-fun` command: the function's signature and grammar."""
    def check(self, term: str) -> list[bool]:
        """Whether `term` gives each example's output under the problem's semantics."""
    def __eq__(self, other: object, /) -> bool: ...
    __hash__: ClassVar[None]  # type: ignore[assignment]
    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]: ...

def sygus_evaluate(
    term: str,
    params: Sequence[tuple[str, str]],
    args: Sequence[_SygusValue],
    semantics: str = "smtlib",
) -> _SygusValue:
    """Evaluates a SyGuS term over `params` on `args` under `semantics`."""

def sygus_bench(
    dataset: SygusSet,
    configs: Sequence[str | dict[str, Any]],
    out: _Path,
    *,
    budget: int = 100000,
    max_depth: int = 8,
    max_size: int = 10000,
    time_limit: float | None = None,
    beam: int | None = None,
    tie_seed: int | None = None,
    cycle: int | None = None,
    max_states: int | None = None,
    equivalence: _Equivalence = None,
    prior: str | None = None,
    prior_samples: _Path | None = None,
    stand_in_samples: int = 20,
    stand_in_rate: float = 0.2,
    seed: int = 0,
    shard: str | None = None,
    problems: Sequence[str] | None = None,
    executor: _Executor | None = None,
    progress: bool | _Progress = True,
) -> list[dict[str, Any]]:
    """Runs configurations over a SyGuS set, resuming from `out`; returns every row."""

# Robot and ball: grid envs and programs

@final
class RobotBallGridCore:
    """One grid env: a task's instances, a fixed `start` and `goal`, or random episodes."""

    def __new__(
        cls,
        start: _State | None = None,
        goal: Sequence[int] | None = None,
        sizes: Sequence[int] | None = None,
        max_steps: int | None = None,
        goal_reward: float = 1.0,
        step_reward: float = -0.01,
        shaping: float = 0.1,
        task: tuple[str, str] | None = None,
    ) -> RobotBallGridCore: ...
    @property
    def max_side(self) -> int:
        """The largest grid side an episode can have."""
    @property
    def max_steps(self) -> int:
        """The step limit."""
    @property
    def steps(self) -> int:
        """Steps taken in the episode."""
    def reset(self, seed: int) -> npt.NDArray[np.int64]:
        """Starts the episode of `seed`; returns its first observation."""
    def step(self, action: int) -> tuple[npt.NDArray[np.int64], float, bool, bool]:
        """Performs action `0..6`; `(observation, reward, terminated, truncated)`."""
    def observation(self) -> npt.NDArray[np.int64]:
        """`[robot x, robot y, ball x, ball y, holds, size, goal x, goal y]`, a new array."""
    def state(self) -> _State:
        """The state now, as a dict."""
    def goal(self) -> tuple[int, int]:
        """The episode's goal cell."""
    def render_ascii(self) -> str:
        """The state drawn as text."""
    def render_rgb(self) -> npt.NDArray[np.uint8]:
        """The state drawn as RGB, `(height, width, 3)` uint8."""

@final
class RobotBallGridVecEnvCore:
    """`n` grid envs stepped together in Rust, writing into arrays the core owns."""

    MAX_ENVS: ClassVar[int]
    def __new__(
        cls,
        n: int,
        start: _State | None = None,
        goal: Sequence[int] | None = None,
        sizes: Sequence[int] | None = None,
        max_steps: int | None = None,
        goal_reward: float = 1.0,
        step_reward: float = -0.01,
        shaping: float = 0.1,
        task: tuple[str, str] | None = None,
    ) -> RobotBallGridVecEnvCore: ...
    @property
    def max_side(self) -> int:
        """The largest grid side an episode can have."""
    def buffers(self) -> _Buffers:
        """The buffers: `(obs, rewards, terminated, truncated)`."""
    def info(self) -> _Info:
        """The info arrays, `(steps, flags)`."""
    def reset(self, seeds: Sequence[int | None]) -> None:
        """New episodes everywhere; writes `obs` and the info arrays."""
    def step(self, actions: npt.NDArray[np.int64]) -> None:
        """Steps every env with its action `0..6`, next-step autoreset."""
    def episode_seed(self, i: int) -> int:
        """The seed of env `i`'s episode."""
    def state(self, i: int) -> _State:
        """The state of env `i`, as a dict."""

def grid_program_actions(program: str, state: _State) -> list[int]:
    """The actions `program` performs from `state`, those that change nothing left out."""

def grid_execute(program: str, state: _State) -> tuple[list[_State], bool]:
    """Runs a grid program from a state: the trace and whether it ended."""

def grid_synthesize(
    traces: Sequence[Sequence[_State]],
    match: _Match = "exact",
    config: _Config = None,
    budget: int = 1000000,
    max_depth: int = 9,
    max_size: int = 18,
    time_limit: float | None = None,
    equivalence: _Equivalence = None,
) -> tuple[str | None, _Stats]:
    """Searches the grid DSL for a program that reproduces grid traces."""

# Robot and ball: the continuous world

def abstract_trace(
    observations: npt.NDArray[np.float32], margin: float | None = None
) -> list[_State]:
    """The grid trace of a trajectory of `RobotBall-v0` observations (one per row)."""

@final
class RobotBallEnvCore:
    """One continuous env (`RobotBall-v0`) of a task, in the shipped world."""

    MAX_CELL_PIXELS: ClassVar[int]
    MAX_FRAME_BYTES: ClassVar[int]
    def __new__(cls, name: str, task_json: str) -> RobotBallEnvCore: ...
    @staticmethod
    def check_action(action: npt.ArrayLike) -> None:
        """Checks `action` as `step` does, stepping nothing."""
    @staticmethod
    def task_json(name: str) -> str:
        """The shipped task `name` as JSON."""
    @staticmethod
    def task_names() -> tuple[list[str], str]:
        """The shipped tasks' names and the default one."""
    @staticmethod
    def world_json() -> str:
        """The shipped world's parameters as JSON."""
    @property
    def observation_bounds(self) -> tuple[list[float], list[float]]:
        """The observation's `(low, high)` bounds."""
    @property
    def max_steps(self) -> int:
        """The task's step limit."""
    @property
    def steps(self) -> int:
        """Steps taken in the episode."""
    def reset(self, seed: int) -> npt.NDArray[np.float32]:
        """Starts the episode of `seed`; returns its first observation."""
    def step(self, action: npt.ArrayLike) -> tuple[npt.NDArray[np.float32], float, bool, bool]:
        """Performs `[vx, vy, grip]`; `(observation, reward, terminated, truncated)`."""
    def observation(self) -> npt.NDArray[np.float32]:
        """The observation now, a new float32 array of 12."""
    def succeeded(self) -> bool:
        """Whether the ball lies, not held, at rest inside the goal cell."""
    def instance(self) -> dict[str, Any]:
        """The episode's grid instance: `{"start": state dict, "goal": (x, y)}`."""
    def render_rgb(self, cell: int = 32) -> npt.NDArray[np.uint8]:
        """The world drawn as RGB, `(height, width, 3)` uint8."""

@final
class RobotBallVecEnvCore:
    """`n` continuous envs stepped together in Rust, writing into arrays the core owns."""

    MAX_ENVS: ClassVar[int]
    def __new__(cls, name: str, task_json: str, n: int) -> RobotBallVecEnvCore: ...
    def buffers(self) -> _Buffers:
        """The buffers: `(obs, rewards, terminated, truncated)`."""
    def info(self) -> _Info:
        """The info arrays, `(steps, flags)`."""
    @property
    def observation_bounds(self) -> tuple[list[float], list[float]]:
        """The observation's `(low, high)` bounds, the same for every env."""
    def reset(self, seeds: Sequence[int | None]) -> None:
        """New episodes everywhere; writes `obs` and the info arrays."""
    def step(self, actions: npt.NDArray[np.float32]) -> None:
        """Steps every env with its row of `actions`, shape `(n, 3)` (GIL released)."""
    def reset_ended(self) -> int:
        """Resets the envs whose episode ended on the last step; returns how many."""
    def instance(self, i: int) -> dict[str, Any]:
        """The grid instance of env `i`'s episode."""
    def episode_seed(self, i: int) -> int:
        """The seed of env `i`'s episode."""
    def succeeded(self) -> list[bool]:
        """Per env: whether its ball lies, not held, at rest inside the goal cell."""

@final
class RobotBallDriver:
    """A grid program driving the continuous robot of `RobotBall-v0`."""

    def __new__(cls, program: str) -> RobotBallDriver: ...
    @property
    def program(self) -> str:
        """The program, as the grid printer writes it."""
    def act(self, obs: npt.NDArray[np.float32]) -> npt.NDArray[np.float32] | None:
        """The action for this observation, or `None` once the program has ended."""
    @property
    def status(self) -> str:
        """`"ready"`, `"running"`, `"finished"`, `"timeout <primitive>"` or `"failed"`."""
    @property
    def state(self) -> _State | None:
        """The grid state the driver last saw, or `None` before the first `act`."""
    @property
    def primitive(self) -> str | None:
        """The primitive in progress, if any."""
    def restart(self) -> None:
        """Back to the start; the next `act` starts the program afresh."""

# Sweeps beyond one process

@final
class BenchUnit:
    """One (problem, configuration) of a sweep with its limits and prior; it pickles."""
    @property
    def key(self) -> str: ...
    @property
    def problem_id(self) -> str: ...
    @property
    def config_name(self) -> str: ...
    def run(self) -> dict[str, Any]: ...
    @staticmethod
    def _from_parts(
        problem: BenchmarkProblem | GridProblem | SygusProblem,
        id: str,
        config: str,
        limits: str,
        prior: str,
    ) -> BenchUnit: ...
    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]: ...

@final
class ResultsWriter:
    """The one writer of a results file, locked against others until closed."""
    def __new__(cls, out: _Path, *, progress: _Progress | None = None) -> ResultsWriter: ...
    def append(self, row: dict[str, Any]) -> bool: ...
    def holds(self, key: str) -> bool: ...
    def rows(self) -> list[dict[str, Any]]: ...
    def close(self) -> None: ...
    def __enter__(self) -> ResultsWriter: ...
    def __exit__(self, kind: object, value: object, traceback: object) -> None: ...

def merge_rows(
    rows: Sequence[dict[str, Any]], sources: Sequence[str] | None = None
) -> tuple[list[dict[str, Any]], int]:
    """Merges result rows, each unit once (see ``tracesynth.merge``); returns the rows kept
    (the dicts given) and the duplicates dropped."""

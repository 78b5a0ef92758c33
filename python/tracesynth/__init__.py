"""tracesynth: robot behaviour learned from demonstrations by program synthesis.

The Rust core lives in :mod:`tracesynth._core`; this package adds the Pythonic layer:

- :mod:`tracesynth.karel` -- the Karel domain: the world, its grammars, parser and interpreter
  (the package's own names), and by module its envs (:mod:`~tracesynth.karel.envs`,
  ``KarelDemo-v0``, registered on import), demos (:mod:`~tracesynth.karel.demos`), programs
  as policies (:mod:`~tracesynth.karel.policy`), the LEAPS / KAREL-HARD task suite
  (:mod:`~tracesynth.karel.leaps`, registered as ``Karel-<Task>-v0``, and
  :mod:`~tracesynth.karel.leaps_suite`, its measured run) and the benchmark sets drawn or
  converted here (:mod:`~tracesynth.karel.package_set`, :mod:`~tracesynth.karel.thesis_import`,
  :mod:`~tracesynth.karel.julia_serialization`).
- :mod:`tracesynth.robotball` -- the robot-and-ball domain: the grid ``RobotBallGrid-v0``
  (:mod:`~tracesynth.robotball.grid`), the continuous ``RobotBall-v0``
  (:mod:`~tracesynth.robotball.continuous`, the package's own names), both registered on
  import, and demos abstracted into grid traces (:mod:`~tracesynth.robotball.demos`).
- What both domains share: the argument checks (:mod:`tracesynth.checks`), an episode's end
  (:mod:`tracesynth.episode`), the vector-env protocol over a Rust core
  (:mod:`tracesynth.vector`), stable-baselines3's ``VecEnv`` over it (:mod:`tracesynth.sb3`),
  transfer to fresh episodes (:mod:`tracesynth.transfer`) and training SB3 agents
  (:mod:`tracesynth.rl`).
- :class:`Problem`, :func:`synthesize`, :func:`configs` -- the synthesis engine on Karel
  demonstrations.
- :class:`Dataset`, :class:`BenchmarkProblem` -- benchmark sets: the thesis' generator and the
  versioned JSON format, the standard set, the thesis' own (``Dataset.thesis()``) and two drawn
  as PyPI ``karel`` 1.3.0 draws them (``Dataset.named("karel-package-shallow")`` and
  ``("karel-package-deep")``); :func:`bench` runs configurations over one, resumably.
- :class:`GridDataset`, :class:`GridProblem` -- the same for the robot-and-ball grid domain;
  :func:`bench` takes them too.
- :mod:`tracesynth.sygus` -- SyGuS string programming by example, the thesis' second
  benchmark: :class:`SygusSet` (the 100 problems of the 2019 PBE strings track, or ``.sl``
  files) and :class:`SygusProblem` under SMT-LIB's or the thesis' semantics; :func:`bench`
  takes a set too.
- :mod:`tracesynth.prior` -- HYSYNTH priors from LLMs: prompts, an OpenAI-compatible client,
  a samples cache; :func:`read_answer`, :func:`count_answers` and :class:`PriorCounts` read
  answers and count their rules per depth.
- :mod:`tracesynth.report` -- the bench report's tables and plots.
- ``tracesynth`` (or ``python -m tracesynth``) -- the command line (:mod:`tracesynth.cli`).

The modules' earlier paths (``tracesynth.envs``, ``tracesynth.demos``, ``tracesynth.grid``,
``tracesynth.leaps``, ``tracesynth.leaps_suite``, ``tracesynth.robotball_demos``,
``tracesynth.karel_package_set``, ``tracesynth.thesis_import``,
``tracesynth.julia_serialization``, ``tracesynth._sb3``) still import: each is the module it
moved to, or re-exports it.
"""

import gymnasium as _gym

# The compatibility paths among these (envs, demos, robotball_demos) are imported so that,
# as before the domains became packages, `import tracesynth` makes them attributes.
from tracesynth import demos as demos
from tracesynth import envs as envs
from tracesynth import karel, prior, robotball, sygus
from tracesynth import robotball_demos as robotball_demos
from tracesynth._core import (
    BenchmarkProblem,
    Dataset,
    GridDataset,
    GridProblem,
    PriorCounts,
    Problem,
    SygusProblem,
    SygusSet,
    SynthesisResult,
    __version__,
    configs,
    count_answers,
    read_answer,
)
from tracesynth._core import bench as _bench
from tracesynth._core import grid_bench as _grid_bench
from tracesynth._core import sygus_bench as _sygus_bench
from tracesynth._core import synthesize as _synthesize
from tracesynth.executors import executor_of
from tracesynth.karel import leaps
from tracesynth.karel.demos import Demo, collect_demos, demo_problem, evaluate_transfer
from tracesynth.karel.policy import ProgramPolicy
from tracesynth.robotball.demos import (
    RobotBallDemo,
    RobotBallProgramPolicy,
    collect_robotball_demos,
    evaluate_robotball_transfer,
    synthesize_robotball,
)
from tracesynth.transfer import TransferRow


def synthesize(problem, config=None, *, match="exact", cut_loops=False, **kwargs):
    """Searches for a program that reproduces a problem's demonstrations.

    ``problem`` is a :class:`Problem`, a :class:`BenchmarkProblem`, or a list of
    :class:`Demo` (from :func:`collect_demos`), which :func:`demo_problem` turns into a
    problem with ``match`` and ``cut_loops`` (failed episodes are left out). ``config`` and
    the keyword arguments are those of ``tracesynth._core.synthesize``: ``budget``,
    ``max_depth``, ``max_size``, ``time_limit``, ``beam``, ``equivalence``, ``prior``.
    """
    if isinstance(problem, list | tuple) and problem and isinstance(problem[0], Demo):
        problem = demo_problem(list(problem), match=match, cut_loops=cut_loops)
    return _synthesize(problem, config, **kwargs)


def bench(dataset, configs, out, *, executor=None, address=None, **kwargs):
    """Runs configurations over a dataset into a resumable JSONL file of result rows.

    ``dataset`` is a Karel :class:`Dataset`, a :class:`GridDataset` or a :class:`SygusSet`;
    the keyword arguments are those of ``tracesynth._core.bench`` (Karel),
    ``tracesynth._core.grid_bench`` (the grid, whose default ``max_size`` is 18 and whose
    HYSYNTH rows take only ``prior="stand-in"``) or ``tracesynth._core.sygus_bench`` (SyGuS,
    whose rows name their problem ``SEMANTICS/ID`` and whose runs are prior-free). All write
    rows of the same format, which ``tracesynth bench report`` reads. ``executor`` is
    ``"local"`` (rayon here, the default), ``"ray"`` (a :class:`~tracesynth.executors.RayExecutor`
    on the cluster at ``address``, or a local one) or a callable ``executor(units, writer)``.
    """
    kwargs["executor"] = executor_of(executor, address)
    if isinstance(dataset, SygusSet):
        return _sygus_bench(dataset, configs, out, **kwargs)
    run = _grid_bench if isinstance(dataset, GridDataset) else _bench
    return run(dataset, configs, out, **kwargs)


_gym.register(
    id="KarelDemo-v0",
    entry_point="tracesynth.karel.envs:KarelDemoEnv",
    vector_entry_point="tracesynth.karel.envs:KarelDemoVecEnv",
)
for _task in leaps.TASKS:
    _gym.register(
        id=leaps.env_id(_task),
        entry_point="tracesynth.karel.envs:KarelDemoEnv",
        vector_entry_point="tracesynth.karel.envs:KarelDemoVecEnv",
        kwargs={"task": _task},
        max_episode_steps=leaps.MAX_EPISODE_STEPS,
    )
_gym.register(
    id="RobotBallGrid-v0",
    entry_point="tracesynth.robotball.grid:RobotBallGridEnv",
    vector_entry_point="tracesynth.robotball.grid:RobotBallGridVecEnv",
)
_gym.register(
    id="RobotBall-v0",
    entry_point="tracesynth.robotball:RobotBallEnv",
    vector_entry_point="tracesynth.robotball:RobotBallVecEnv",
)

__all__ = [
    "RobotBallDemo",
    "RobotBallProgramPolicy",
    "collect_robotball_demos",
    "evaluate_robotball_transfer",
    "synthesize_robotball",
    "BenchmarkProblem",
    "Dataset",
    "Demo",
    "GridDataset",
    "GridProblem",
    "PriorCounts",
    "Problem",
    "ProgramPolicy",
    "SygusProblem",
    "SygusSet",
    "SynthesisResult",
    "TransferRow",
    "__version__",
    "bench",
    "collect_demos",
    "configs",
    "count_answers",
    "demo_problem",
    "evaluate_transfer",
    "karel",
    "leaps",
    "prior",
    "read_answer",
    "robotball",
    "sygus",
    "synthesize",
]

"""The run's names, defined once (runtime/choices.py), are the ones each layer implements."""

import subprocess
import sys

import pytest

from runtime import choices
from runtime.engine import RunOptions
from runtime.errors import RuntimeFault
from runtime.perception.registry import available_perceptions
from runtime.sim.simulation import MODES as SIMULATION_MODES
from sotlang import execution


def test_each_name_is_implemented_and_labelled():
    assert tuple(SIMULATION_MODES) == choices.MODES
    assert available_perceptions() == choices.PERCEPTIONS
    assert set(choices.LABELS) == {*choices.MODES, *choices.PERCEPTIONS}
    # the language package's options and the command line read the same tuples
    assert (execution.MODES, execution.PERCEPTIONS, execution.SOLVERS) == (
        choices.MODES,
        choices.PERCEPTIONS,
        choices.SOLVERS,
    )


def test_the_engines_options_refuse_a_name_with_the_choices(tmp_path):
    for field, value in (("mode", "physical"), ("perception", "lidar"), ("solver", "qp")):
        with pytest.raises(RuntimeFault, match=f"{field} must be one of .*, not '{value}'"):
            RunOptions(out=tmp_path, **{field: value})
        with pytest.raises(ValueError):  # a caller's mistake, as the language package's API says
            RunOptions(**{field: value})


def test_the_run_options_load_nothing_heavy():
    """One definition of a run's options, for the command line and the engine: importing it
    loads neither MuJoCo, Pinocchio, numba nor numpy."""
    code = (
        "import sys, runtime.run_options; "
        "print(sorted(m for m in ('mujoco', 'pinocchio', 'numba', 'numpy') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_the_names_load_nothing_heavy():
    """``sotlang lint`` and ``--help`` know the names without MuJoCo, Pinocchio or numba."""
    code = (
        "import sys, runtime.choices; "
        "print(sorted(m for m in ('mujoco', 'pinocchio', 'numba', 'numpy') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"

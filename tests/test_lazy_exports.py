import subprocess
import sys

import pytest

import tdex_data
import tdex_models
import tdex_sim
import tdex_viz


@pytest.mark.parametrize("package", [tdex_data, tdex_models, tdex_viz, tdex_sim])
def test_every_export_resolves(package):
    for name in package.__all__:
        assert getattr(package, name) is not None
    with pytest.raises(AttributeError, match="no attribute 'missing'"):
        package.missing  # noqa: B018


def test_importing_the_packages_loads_neither_torch_nor_lerobot():
    code = (
        "import sys, tdex_data, tdex_models, tdex_viz, tdex_sim, pipelines.cli; "
        "print('torch' in sys.modules, 'lerobot' in sys.modules, 'rerun' in sys.modules, 'mujoco' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False", "False", "False"]

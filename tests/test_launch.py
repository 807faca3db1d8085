"""Launch helpers: the first-run kernel notice, a quiet Warp start on machines without a GPU driver, and the
physics overrides a benchmark hands to ``make_task_env``."""

import subprocess
import sys
from types import SimpleNamespace

import pytest
import warp as wp

from tac_loco import launch


def test_kernel_notice_only_while_the_cache_is_cold(tmp_path, monkeypatch):
    launch.init_warp()  # Warp's first initialisation appends its version to the cache folder
    monkeypatch.setattr(wp.config, "kernel_cache_dir", str(tmp_path))
    notice = launch.kernel_cache_notice("cpu")
    assert notice is not None and "0 modules cached" in notice and "cpu" in notice
    for index in range(launch.WARM_CACHE_MODULES):
        module = tmp_path / f"wp_module_{index}"
        module.mkdir()
        (module / f"wp_module_{index}.cpu0123.o").write_bytes(b"")
    assert launch.kernel_cache_notice("cpu") is None
    assert launch.kernel_cache_notice("cuda:0") is not None  # CPU objects do not warm the CUDA cache


def test_warp_starts_without_driver_warning_or_banner():
    code = "from tac_loco.launch import init_warp; init_warp(); import warp as wp; print(wp.get_devices())"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert "Warp CUDA warning" not in result.stderr and "initialized:" not in result.stdout


def test_physics_transform_sets_the_scene_physics_and_refuses_an_unknown_field_before_any_build():
    from tac_loco.sim import PhysicsCfg

    transform, fields = launch.physics_transform(["iterations=7", "impratio=5"])
    cfg = SimpleNamespace(scene=SimpleNamespace(physics=PhysicsCfg()))
    transform(cfg)
    assert fields == {"iterations": 7, "impratio": 5}
    assert (cfg.scene.physics.iterations, cfg.scene.physics.impratio) == (7, 5)
    with pytest.raises(ValueError, match="--physics 'iteration' is not a field of PhysicsCfg; allowed"):
        launch.physics_transform(["iteration=7"])

"""Launch helpers: the first-run kernel notice and a quiet Warp start on machines without a GPU driver."""

import subprocess
import sys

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

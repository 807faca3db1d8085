"""Shared test settings: Warp on the CPU, quiet, so the suite runs on CI's GPU-less machines."""

import warp as wp

wp.config.log_level = wp.LOG_WARNING

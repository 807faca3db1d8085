"""Evaluation as in the paper: unbiased episode selection (``rollout``), the numbers (``metrics``), the figures
(``plots``), generalisation scenarios (``scenario``) and the side-by-side comparison (``compare``)."""

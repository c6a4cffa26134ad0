"""ZMP preview control of the cart-table model (Kajita et al. 2003, ICRA), re-exported from
:mod:`biped_envs.gait.preview` so that controllers and environments share one implementation."""

from biped_envs.gait.preview import (PreviewController, PreviewGains, TwoStagePreviewController,
                                     cart_table_matrices, preview_gains, preview_samples)

__all__ = ["PreviewController", "PreviewGains", "TwoStagePreviewController", "cart_table_matrices",
           "preview_gains", "preview_samples"]

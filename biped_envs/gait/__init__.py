"""Walking pattern generation: footstep plans, ZMP reference, cart-table preview control of the
CoM (Kajita et al. 2003), swing-foot trajectories and support phases. Pure numpy/scipy; no agent
code, so the environments can use it for commands, observations and rewards."""

from biped_envs.gait.preview import (PreviewController, PreviewGains, TwoStagePreviewController,
                                     cart_table_matrices, preview_gains, preview_samples)

__all__ = ["PreviewController", "PreviewGains", "TwoStagePreviewController", "cart_table_matrices",
           "preview_gains", "preview_samples"]

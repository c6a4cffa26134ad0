"""Walking pattern generation: footstep plans, ZMP reference, cart-table preview control of the
CoM (Kajita et al. 2003), swing-foot trajectories and support phases. Pure numpy/scipy; no agent
code, so the environments can use it for commands, observations and rewards."""

from biped_envs.gait.footsteps import (LEFT, RIGHT, FootstepPlan, max_step_length, plan_footsteps,
                                       plan_from_velocity, validate_plan)
from biped_envs.gait.pattern_generator import (HOAP3_GAIT, GaitParameters, GaitTargets,
                                               WalkingPatternGenerator)
from biped_envs.gait.phases import (DOUBLE_SUPPORT, FINAL_STANCE, SINGLE_LEFT, SINGLE_RIGHT,
                                    SupportPhaseMachine, support_phase)
from biped_envs.gait.preview import (PreviewController, PreviewGains, TwoStagePreviewController,
                                     cart_table_matrices, preview_gains, preview_samples)
from biped_envs.gait.swing import FEET, foot_poses, swing_trajectory
from biped_envs.gait.zmp_reference import sample_zmp_reference, zmp_reference

__all__ = [
    "LEFT", "RIGHT", "FootstepPlan", "max_step_length", "plan_footsteps", "plan_from_velocity",
    "validate_plan", "HOAP3_GAIT", "GaitParameters", "GaitTargets", "WalkingPatternGenerator",
    "DOUBLE_SUPPORT", "FINAL_STANCE", "SINGLE_LEFT", "SINGLE_RIGHT", "SupportPhaseMachine",
    "support_phase", "PreviewController", "PreviewGains", "TwoStagePreviewController",
    "cart_table_matrices", "preview_gains", "preview_samples", "FEET", "foot_poses",
    "swing_trajectory", "sample_zmp_reference", "zmp_reference",
]

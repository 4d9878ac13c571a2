"""Figures: one function per paper figure, each drawing from saved data (``figures/data``).

- :mod:`.style`     text sizes that print at 8 pt (:func:`apply_style`, applied explicitly).
- :mod:`.plots`     the paper's figures and the package's own, and :func:`save` (PNG and PDF).
- :mod:`.diagrams`  the block diagrams of Figs. 1-3, drawn from code.

Figures never simulate: they read a run's data or a table.
"""
from .plots import (
    ANIMATION,
    ATLAS_COLUMNS,
    CHANNELS_2D,
    CHANNELS_3D,
    STATUS_STYLE,
    View,
    add_ghost,
    align_zeros,
    fig04_hands,
    fig08_d_lti,
    fig_atlas,
    fig_disturbance,
    fig_dk_iterate,
    fig_robstab_mu,
    fig_robustness,
    fig_run,
    fig_strip,
    fig_tuning_sweeps,
    legend_below,
    main,
    plot_dscales,
    plot_mu,
    plot_pose_response,
    plot_weights,
    render_frames,
    save,
    save_animation,
)
from .style import MIN_PRINT_PT, PRINT_WIDTH_IN, STYLE, apply_style, check_print_size, print_text_sizes

__all__ = ["ATLAS_COLUMNS", "CHANNELS_2D", "CHANNELS_3D", "STATUS_STYLE", "align_zeros", "fig04_hands",
           "fig08_d_lti", "fig_atlas", "fig_disturbance", "fig_dk_iterate", "fig_robstab_mu", "fig_robustness",
           "fig_run", "fig_strip",
           "fig_tuning_sweeps", "legend_below", "main", "plot_dscales", "plot_mu", "plot_pose_response",
           "plot_weights", "render_frames", "save", "save_animation", "MIN_PRINT_PT", "PRINT_WIDTH_IN",
           "STYLE", "apply_style", "check_print_size", "print_text_sizes", "View", "ANIMATION", "add_ghost"]

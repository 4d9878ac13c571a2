"""dexlib.robust: mu analysis and mu-synthesis for python-control StateSpace systems.

Knows nothing of hands.  Names and meanings follow MATLAB's Robust Control Toolbox:

- :func:`mussv`      bounds of the structured singular value (real, complex, mixed blocks)
- :func:`robstab`    robust stability margin of an M-Delta loop
- :func:`hinfsyn`    H-infinity synthesis with the standard assumptions checked first
- :func:`dksyn`      D-K iteration (alias :func:`musyn`); ``mixed=True`` for D-G-K; :class:`DKIteration`
                    the same with its strategies passed in (K-step, mu-step, D-fit, stopping)
- :func:`rp_table`   robust performance of controllers side by side (complex / mixed mu)
- :func:`balred`     balanced truncation, unstable part kept whole
- :func:`save_controller`, :func:`load_controller`  controller files (.npz / .mat)
- :func:`resolve_options`  the options records of the entry points (``robstab(M, blk, options=opts)``
  or ``robstab(M, blk, tol=...)``: every field of the record is also a keyword)
- :func:`ureal`, :func:`ultidyn`, :func:`uss`, :func:`tf`, :func:`lftdata`, :func:`usample`,
  :func:`usubs` uncertain parameters, dynamics, transfer functions and systems
  (:mod:`dexlib.robust.uncertain`), and their interconnections :func:`feedback`,
  :func:`series`, :func:`parallel`, :func:`append`, :func:`connect`, :func:`interconnect`, :func:`lft`,
  :func:`block`, :func:`hstack`, :func:`vstack`, :func:`state_space`, :func:`inv`

Block structures are MATLAB ``blk`` rows: ``[-k, 0]`` real repeated scalar, ``[k, 0]``
complex repeated scalar, ``[p, q]`` full complex p x q block.
"""
from .blocks import Block, NoUncertaintyError, parse_blk
from .dk import (
    DKIteration,
    DKResult,
    DKRunOptions,
    DksynOptions,
    DScaleFit,
    HinfKStep,
    MuStep,
    Plateau,
    RpTableOptions,
    dksyn,
    musyn,
    rp_table,
)
from .hinf import AssumptionError, HinfResult, HinfsynOptions, UnstableError, check_assumptions, hinfnorm, hinfsyn
from .io import Sizes, closed_loop, load_controller, save_controller, uncertain_closed_loop
from .mu import MuResult, MussvOptions, freqresp, mussv
from .options import resolve_options
from .reduce import Reduction, balred
from .robstab import RobstabOptions, RobstabResult, robstab, spectral_abscissa
from .uncertain import (
                        UncertainSystem,
                        UncertainTF,
                        append,
                        block,
                        connect,
                        feedback,
                        hstack,
                        interconnect,
                        inv,
                        lft,
                        lftdata,
                        parallel,
                        series,
                        state_space,
                        tf,
                        ultidyn,
                        ureal,
                        usample,
                        uss,
                        usubs,
                        vstack,
)

__all__ = ["Block", "NoUncertaintyError", "UnstableError", "UncertainTF", "tf", "lft", "interconnect", "parse_blk", "Sizes", "DKResult", "DKIteration", "HinfKStep", "MuStep", "DScaleFit", "Plateau", "DksynOptions", "DKRunOptions", "RpTableOptions", "dksyn", "musyn", "rp_table", "AssumptionError", "HinfResult",
           "check_assumptions", "hinfnorm", "HinfsynOptions", "hinfsyn", "closed_loop", "load_controller",
           "save_controller", "uncertain_closed_loop", "MuResult", "freqresp", "MussvOptions", "mussv",
           "resolve_options", "Reduction", "balred", "RobstabOptions", "RobstabResult", "robstab", "spectral_abscissa",
           "UncertainSystem", "lftdata", "ultidyn", "ureal", "usample", "uss", "usubs", "append", "block",
           "connect", "feedback", "hstack", "inv", "parallel", "series", "state_space", "vstack"]

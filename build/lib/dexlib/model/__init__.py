"""The hands and the object: MuJoCo models and kinematics (:mod:`.hand`), the composite
dynamics of Eqs. (1)-(4) (:mod:`.dynamics`), the LFT of Eqs. (5)-(15) (:mod:`.lft`), the
reference motions of Sec. VI-D (:mod:`.reference`) and d_LTI along them (:mod:`.trajectory`)."""

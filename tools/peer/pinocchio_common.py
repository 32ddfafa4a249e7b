"""What the Pinocchio reference scripts share: the model built from locoman's request, the
mapping of joint and frame names, and configurations translated from locoman's layout.

locoman's q is p(3), quat xyzw(4), one angle per joint (in the request's `joints` order);
Pinocchio's free-flyer q is the same base part, then its own joint order, with (cos, sin) for
continuous joints. `cols[i]` is the Pinocchio velocity index of locoman's velocity index i.
"""

import numpy as np
import pinocchio as pin


class PeerModel:
    def __init__(self, inp):
        self.model = pin.buildModelFromUrdf(inp["urdf"], pin.JointModelFreeFlyer())
        self.data = self.model.createData()
        self.jids = []
        for n in inp["joints"]:
            if not self.model.existJointName(n):
                raise SystemExit(f"pinocchio has no joint named {n!r}")
            self.jids.append(self.model.getJointId(n))
        self.cols = list(range(6)) + [self.model.joints[j].idx_v for j in self.jids]
        if len(self.cols) != self.model.nv:
            raise SystemExit(f"nv mismatch: pinocchio {self.model.nv}, locoman {len(self.cols)}")
        self.fids = {n: self._frame_id(n) for n in inp["frames"]}

    def _frame_id(self, name):
        frames = self.model.frames
        cands = [i for i, fr in enumerate(frames) if fr.name == name
                 and fr.type in (pin.FrameType.BODY, pin.FrameType.FIXED_JOINT)]
        if not cands:
            raise SystemExit(f"pinocchio has no body/fixed-joint frame named {name!r}")
        body = [i for i in cands if frames[i].type == pin.FrameType.BODY]
        return (body or cands)[0]

    def q(self, ql):
        """A configuration in locoman's layout as Pinocchio's q."""
        q = np.zeros(self.model.nq)
        q[:7] = ql[:7]
        for k, j in enumerate(self.jids):
            jm = self.model.joints[j]
            val = ql[7 + k]
            if jm.nq == 1:
                q[jm.idx_q] = val
            elif jm.nq == 2:
                q[jm.idx_q] = np.cos(val)
                q[jm.idx_q + 1] = np.sin(val)
            else:
                raise SystemExit(f"unexpected joint nq {jm.nq}")
        return q

    def v(self, vl):
        """A velocity (or acceleration) in locoman's order as Pinocchio's."""
        out = np.zeros(self.model.nv)
        out[self.cols] = vl
        return out

"""VOModel with XVO's interface; its outputs are affine in the input's channel means."""
import os

import numpy as np
import torch
import torch.nn as nn

from .flownet import FlowNet


class VOModel(nn.Module):
    def __init__(self):
        super().__init__()
        self.encoder = FlowNet()
        self.pose_weight = nn.Parameter(torch.zeros(6, 6, dtype=torch.float64))
        self.pose_bias = nn.Parameter(torch.zeros(6, dtype=torch.float64))
        self.fisher_weight = nn.Parameter(torch.zeros(9, 6, dtype=torch.float64))
        self.fisher_bias = nn.Parameter(torch.zeros(9, dtype=torch.float64))
        self.calls = 0

    def forward(self, x):
        call, self.calls = self.calls, self.calls + 1
        dump = os.environ.get("XVO_STANDIN_DUMP")
        calls = [int(c) for c in os.environ.get("XVO_STANDIN_DUMP_CALLS", "").split(",") if c]
        if dump and call in calls:
            np.save(os.path.join(dump, "input_%02d.npy" % call), x[0].cpu().numpy())
        means = x.double().mean(dim=(2, 3))  # batch x 6: previous R, G, B, current R, G, B
        pose = (means @ self.pose_weight.T + self.pose_bias).float()
        a = (means @ self.fisher_weight.T + self.fisher_bias).float()
        once = os.environ.get("XVO_STANDIN_BAD_POSE_ONCE")
        if once and os.path.exists(once):  # a model of the wrong shape, for one call of the run
            os.remove(once)
            pose = torch.cat((pose, pose[:, :1]), 1)
        return pose, a, None, None, None, None

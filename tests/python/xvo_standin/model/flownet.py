"""The flow encoder's set-up as XVO's model/flownet.py does it: the YAML is opened when the model is built."""
import json
import os

import torch.nn as nn
import yaml

from params import par


class FlowNet(nn.Module):
    def __init__(self):
        super().__init__()
        path = par.pretrained_flownet_path + "/kitti.yaml"
        with open(path) as f:
            network = yaml.safe_load(f)["network"]
        self.config = {"path": os.path.abspath(path), "cwd": os.getcwd(), "multi_modal": par.multi_modal,
                       "flow_multiplier": network["flow_multiplier"], "deform_bias": network["deform_bias"],
                       "upfeat_ch": network["upfeat_ch"]}
        dump = os.environ.get("XVO_STANDIN_DUMP")
        if dump:
            with open(os.path.join(dump, "config.json"), "w") as f:
                json.dump(self.config, f)

# As in h2xlab/XVO params.py at its head: the flow configuration lives in a
# folder of the authors' machine, which a user's machine does not have.
class Parameters:
    def __init__(self):
        self.img_w = 640
        self.img_h = 384
        self.multi_modal = True  # the adapter must switch this off
        self.pretrained_flownet_path = "/data/lei/DeepVO/FlowNet_checkpoints/MaskFlownet"


par = Parameters()

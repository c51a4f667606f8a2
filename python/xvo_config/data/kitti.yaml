# The MaskFlownet configuration XVO's flow encoder reads when it is built:
# h2xlab/XVO model/flownet.py opens par.pretrained_flownet_path + "/kitti.yaml"
# (the head of the repository, a folder on the authors' machine) or
# "./data//kitti.yaml" (its first release), and data/kitti.yaml is not in the
# repository. python/xvo_backend.py points the model at this folder instead.
#
# MaskFlownet_S and MaskFlownet read three keys under `network` and fall back
# to defaults for missing ones (model/MaskFlownet.py: flow_multiplier 1.,
# deform_bias True, upfeat_ch [16, 16, 16, 16]). MaskFlownet's own KITTI
# configurations (microsoft/MaskFlownet network/config/kitti.yaml and
# MaskFlownet_kitti.yaml) set none of them, so the network XVO initialises
# from MaskFlownet's KITTI checkpoint is built with those defaults. They are
# written out here so that the model is built the same way and says nothing
# about defaults; upfeat_ch fixes layer shapes, so a wrong value would make
# the checkpoint fail to load rather than change results silently.
network:
  flow_multiplier: 1.0
  deform_bias: true
  upfeat_ch: [16, 16, 16, 16]

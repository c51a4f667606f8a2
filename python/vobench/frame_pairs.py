"""Frame pairs for training: consecutive frames, their relative GT pose and intrinsics.

FramePairs is a map-style dataset: len() and [i], the protocol of torch.utils.data.Dataset, so
torch.utils.data.DataLoader takes it as it is (its default collate stacks the NumPy arrays into
tensors). torch is never imported here: the class works, and is tested, without it.
"""

import numpy as np

from . import _core


class FramePairs:
    """Pairs (i, i + stride) of frames of one or more sequences.

    source: a vobench.Dataset (its sequences selected by split, ids and tags, as
    Dataset.sequences selects them), a vobench.Sequence, or a list of Sequences.

    Item k is a dict:
      image0, image1  H x W x 3 uint8 (color "rgb" or "bgr") or H x W ("gray"), read by the loaders'
                      image reader; the image paths instead when read_images=False
      T_rel           4 x 4 T_(i, i+stride) = T_world_cam_i^-1 T_world_cam_(i+stride): the pose of
                      the second camera in the first (OpenCV axes, metres), from the C++ loaders
      K               3 x 3 intrinsics of the first frame's camera (NaN when the camera has none)
      t_ns            int64 [t_i, t_(i+stride)]
      frames          int64 [i, i+stride] (positions in the sequence)
      sequence, dataset  the sequence id and dataset name
    T_rel and K are `pose_dtype` (float32 by default, what a network takes). Pairs without both
    GT poses are skipped unless require_gt=False (their T_rel is NaN). `transform`, when given, is
    applied to every item (e.g. image normalisation).
    """

    def __init__(self, source, *, stride=1, read_images=True, color="rgb", pose_dtype=np.float32,
                 split=None, ids=None, tags=None, require_gt=True, transform=None):
        if stride < 1:
            raise ValueError("stride: %r; expected a positive frame step" % (stride,))
        if color not in ("rgb", "bgr", "gray"):
            raise ValueError("color: %r; expected rgb, bgr or gray" % (color,))
        self.stride = int(stride)
        self.read_images = bool(read_images)
        self.color = color
        self.pose_dtype = np.dtype(pose_dtype)
        self.transform = transform
        self.sequences = self._load(source, split, ids, tags)
        self._relative = []
        # Per sequence once, not per item: stamps and image paths.
        self._stamps = [s.stamps_ns for s in self.sequences]
        self._paths = [s.image_paths for s in self.sequences] if not self.read_images else None
        sequence_numbers, firsts = [], []
        for number, sequence in enumerate(self.sequences):
            relative = sequence.relative_poses(self.stride)
            keep = np.arange(len(relative))
            if require_gt:
                keep = keep[~np.isnan(relative[:, 0, 0])]
            self._relative.append(relative.astype(self.pose_dtype))
            sequence_numbers.append(np.full(len(keep), number, dtype=np.int64))
            firsts.append(keep.astype(np.int64))
        self._sequence_of = np.concatenate(sequence_numbers) if sequence_numbers else np.zeros(0, np.int64)
        self._first = np.concatenate(firsts) if firsts else np.zeros(0, np.int64)

    @staticmethod
    def _load(source, split, ids, tags):
        if isinstance(source, _core.Dataset):
            return [source.load(info.id) for info in source.sequences(split=split, ids=ids, tags=tags)]
        if split is not None or ids is not None or tags is not None:
            raise TypeError("split, ids and tags select the sequences of a vobench.Dataset")
        if isinstance(source, _core.Sequence):
            return [source]
        sequences = list(source)
        if not all(isinstance(s, _core.Sequence) for s in sequences):
            raise TypeError("source: expected a vobench.Dataset, a vobench.Sequence or a list of Sequences")
        return sequences

    def __len__(self):
        return len(self._first)

    def __getitem__(self, k):
        n = len(self._first)
        if k < 0:
            k += n
        if not 0 <= k < n:
            raise IndexError("pair %d of %d" % (k, n))
        number = int(self._sequence_of[k])
        sequence = self.sequences[number]
        i = int(self._first[k])
        j = i + self.stride
        K = sequence.intrinsics_of(i)
        item = {
            "T_rel": self._relative[number][i].copy(),
            "K": np.full((3, 3), np.nan, self.pose_dtype) if K is None else K.astype(self.pose_dtype),
            "t_ns": self._stamps[number][[i, j]],
            "frames": np.array([i, j], dtype=np.int64),
            "sequence": sequence.id,
            "dataset": sequence.dataset,
        }
        if self.read_images:
            item["image0"] = sequence.read_image(i, self.color)
            item["image1"] = sequence.read_image(j, self.color)
        else:
            item["image0"] = self._paths[number][i]
            item["image1"] = self._paths[number][j]
        return self.transform(item) if self.transform is not None else item

    def __repr__(self):
        return "<vobench.FramePairs %d pairs of %d sequences, stride %d>" % (
            len(self), len(self.sequences), self.stride)

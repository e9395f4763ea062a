"""Models exported by ``cmpflow export model`` (the learning plugin's learning.ExportModel) as
``torch.nn.Module``s with the C++ networks' architecture (plugins/learning/src/networks.cpp,
layer by layer, in the same order of operations) and their inference (inference.cpp).

    m = cmpflow.models.load("export-dir")      # model.json + model.pt
    w = m.sample(image, task, n=20)             # (images * n) x W weights, w-space, float64
    px = m.localize(image, task)                # ln: images x 2 goal pixels (u, v)

An image is a uint8 RGB array (H x W x 3, or N x H x W x 3) at the network's input size
(``m.width`` x ``m.height``; another size is resized with OpenCV's INTER_AREA, as the C++ does,
when python3-opencv is installed), or the preprocessed float tensor N x 3 x H x W
(``preprocess``). docs/python.md, "cmpflow.models".
"""

import json
import os

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from .errors import ModelError

FORMAT = "cmpflow-model-export"
VERSION = 1


def _conv_out(n, kernel, stride, pad):
    return (n + 2 * pad - kernel) // stride + 1


def _map_size(n):
    return _conv_out(_conv_out(n, 5, 2, 2), 3, 2, 1)


class SpatialSoftArgmax(nn.Module):
    """Expected (x, y) of each channel's softmax on a [-1, 1] grid of pixel centres (Levine et al.
    2016, sec. 4.2); the temperature exp(log_temperature) is a parameter."""

    def __init__(self):
        super().__init__()
        self.log_temperature = nn.Parameter(torch.zeros(1))

    def forward(self, x):
        b, c, h, w = x.shape
        p = torch.softmax((x * (-self.log_temperature).exp()).reshape(b, c, h * w), -1)
        p = p.reshape(b, c, h, w)
        xs = torch.linspace(-1.0, 1.0, w, dtype=x.dtype) if w > 1 else torch.zeros(1, dtype=x.dtype)
        ys = torch.linspace(-1.0, 1.0, h, dtype=x.dtype) if h > 1 else torch.zeros(1, dtype=x.dtype)
        ex = (p.sum(2) * xs).sum(-1)
        ey = (p.sum(3) * ys).sum(-1)
        return torch.stack([ex, ey], -1)


def task_conv(conv, features, onehot):
    """conv(features + the one-hot tiled as K constant maps), as networks.cpp's task_conv."""
    c, k = features.shape[1], onehot.shape[1]
    h, w = features.shape[2], features.shape[3]
    weight = conv.weight
    y = F.conv2d(features, weight.narrow(1, 0, c), conv.bias, conv.stride, conv.padding)
    maps = torch.eye(k, dtype=features.dtype).view(k, k, 1, 1).expand(k, k, h, w)
    patterns = F.conv2d(maps.contiguous(), weight.narrow(1, c, k), None, conv.stride, conv.padding)
    return y + torch.mm(onehot, patterns.view(k, -1)).view_as(y)


class ConvTrunk(nn.Module):
    def __init__(self, channels):
        super().__init__()
        self.conv1 = nn.Conv2d(3, channels, 5, stride=2, padding=2)
        self.conv2 = nn.Conv2d(channels, channels, 3, stride=2, padding=1)

    def forward(self, x):
        return torch.relu(self.conv2(torch.relu(self.conv1(x))))


class ContextEmbedding(nn.Module):
    def __init__(self, c):
        super().__init__()
        ch, k = c["channels"], c["num_classes"]
        self.early = c["task_fusion"] == "early"
        self.trunk = ConvTrunk(ch)
        self.conv3 = nn.Conv2d(ch + (k if self.early else 0), ch, 3, padding=1)
        self.conv4 = nn.Conv2d(ch, ch, 3, padding=1)
        if c["spatial_softmax"]:
            self.sas = SpatialSoftArgmax()
            features = 2 * ch
        else:
            self.sas = None
            features = ch * _map_size(c["height"]) * _map_size(c["width"])
        self.fc1 = nn.Linear(features + k, c["hidden"])
        self.fc2 = nn.Linear(c["hidden"], c["hidden"])

    def forward(self, images, onehot):
        f = self.trunk(images)
        f = torch.relu(task_conv(self.conv3, f, onehot) if self.early else self.conv3(f))
        f = torch.relu(self.conv4(f))
        f = self.sas(f).flatten(1) if self.sas is not None else f.flatten(1)
        h = torch.relu(self.fc1(torch.cat([f, onehot], 1)))
        return torch.relu(self.fc2(h))


def _weight_buffers(module, w):
    module.register_buffer("w_mean", torch.zeros(w))
    module.register_buffer("w_std", torch.ones(w))
    module.register_buffer("w_metric", torch.eye(w))
    module.register_buffer("w_metric_inv", torch.eye(w))


def _split_gaussian(out):
    mean, logvar = out.chunk(2, -1)
    return mean, logvar.clamp(-12.0, 6.0)


class Model(nn.Module):
    """What every exported model has: ``kind``, ``net`` (the network's shape), ``config`` (the
    checkpoint's config map, strings: basis, space, grasp heights, ...), ``width``, ``height``,
    ``num_classes``; ``preprocess`` and ``onehot``."""

    def __init__(self, net, config):
        super().__init__()
        self.kind = net["kind"]
        self.net = dict(net)
        self.config = dict(config)
        self.width, self.height = net["width"], net["height"]
        self.num_classes = net["num_classes"]

    def preprocess(self, image):
        """uint8 RGB (H x W x 3 or N x H x W x 3, any size) -> float N x 3 x H x W in
        [-0.5, 0.5] at the network's size; a float tensor is taken as already preprocessed."""
        if isinstance(image, torch.Tensor) and image.is_floating_point():
            x = image if image.dim() == 4 else image.unsqueeze(0)
            if tuple(x.shape[1:]) != (3, self.height, self.width):
                raise ValueError("a preprocessed image is N x 3 x %d x %d, got %s"
                                 % (self.height, self.width, tuple(x.shape)))
            return x
        a = np.asarray(image)
        if a.ndim == 3:
            a = a[None]
        if a.ndim != 4 or a.shape[3] != 3 or a.dtype != np.uint8:
            raise ValueError("an image is uint8 H x W x 3 (RGB) or N x H x W x 3, got %s %s"
                             % (a.dtype, a.shape))
        if a.shape[1:3] != (self.height, self.width):
            try:
                import cv2
            except ImportError as e:
                raise ValueError("the image is %d x %d, the network's input %d x %d; resize it "
                                 "(python3-opencv does it as the C++ does)"
                                 % (a.shape[2], a.shape[1], self.width, self.height)) from e
            a = np.stack([cv2.resize(i, (self.width, self.height), interpolation=cv2.INTER_AREA)
                          for i in a])
        t = torch.from_numpy(np.ascontiguousarray(a))
        return t.permute(0, 3, 1, 2).to(torch.float32).div_(255.0).sub_(0.5).contiguous()

    def onehot(self, task, count):
        t = np.atleast_1d(np.asarray(task, dtype=np.int64))
        if t.size == 1 and count > 1:
            t = np.repeat(t, count)
        if t.size != count:
            raise ValueError("%d images but %d tasks" % (count, t.size))
        if (t < 0).any() or (t >= self.num_classes).any():
            raise ValueError("task class %d is outside the model's %d classes"
                             % (int(t[(t < 0) | (t >= self.num_classes)][0]), self.num_classes))
        return F.one_hot(torch.from_numpy(t), self.num_classes).to(torch.float32)

    def basis(self):
        """The weights' RBF basis (cmpflow.primitives.RbfBasis) and space, from the config."""
        from .primitives import RbfBasis
        c = self.config
        return RbfBasis(int(c["basis_kernels"]), float(c["basis_width"]),
                        int(c["basis_dims"])), c.get("space", "position")


def _denormalize(w_norm, m):
    return torch.matmul(w_norm * m.w_std, m.w_metric_inv.t()) + m.w_mean


class CmpNet(Model):
    """The CMP conditional VAE; ``sample`` decodes z from the prior p(z | c, t) (or N(0, I))."""

    def __init__(self, net, config):
        super().__init__(net, config)
        h, l, w = net["hidden"], net["latent"], net["weight_dim"]
        self.latent = l
        self.embedding = ContextEmbedding(net)
        self.enc1 = nn.Linear(h + w, h)
        self.enc2 = nn.Linear(h, 2 * l)
        if net["learned_prior"]:
            self.prior1 = nn.Linear(h, h)
            self.prior2 = nn.Linear(h, 2 * l)
        else:
            self.prior1 = self.prior2 = None
        self.dec1 = nn.Linear(h + l, h)
        self.dec2 = nn.Linear(h, h)
        self.dec3 = nn.Linear(h, w)
        self.register_buffer("dec_log_sigma", torch.zeros(w))
        _weight_buffers(self, w)

    def prior(self, h):
        if self.prior1 is None:
            z = torch.zeros(h.shape[0], self.latent, dtype=h.dtype)
            return z, z
        return _split_gaussian(self.prior2(torch.relu(self.prior1(h))))

    def posterior(self, h, w_norm):
        return _split_gaussian(self.enc2(torch.relu(self.enc1(torch.cat([h, w_norm], 1)))))

    def decode(self, h, z):
        a = torch.relu(self.dec1(torch.cat([h, z], 1)))
        return self.dec3(torch.relu(self.dec2(a)))

    @torch.no_grad()
    def sample(self, image, task, n=1, z=None, eps=None, mean=False):
        """(images * n) x W weights in w-space (rows [i n, (i+1) n) are image i's), as
        learning.SampleWeights: z = the prior's mean + its sigma * eps, eps ~ N(0, I) (torch's
        generator) unless given ((images * n) x latent), or z given directly, or the prior's
        mean (``mean=True``); w = the decoder's mean, denormalised."""
        x = self.preprocess(image)
        h = self.embedding(x, self.onehot(task, x.shape[0])).repeat_interleave(n, 0)
        pm, plv = self.prior(h)
        shape = (h.shape[0], self.latent)
        if z is not None:
            z = torch.as_tensor(np.asarray(z, dtype=np.float32)).reshape(shape)
        elif mean:
            z = pm
        else:
            e = torch.randn(shape) if eps is None else \
                torch.as_tensor(np.asarray(eps, dtype=np.float32)).reshape(shape)
            z = pm + (0.5 * plv).exp() * e
        return _denormalize(self.decode(h, z), self).to(torch.float64).numpy()


class NnNet(Model):
    """The NN baseline: the context network regressing w (``sample`` repeats it n times)."""

    def __init__(self, net, config):
        super().__init__(net, config)
        self.embedding = ContextEmbedding(net)
        self.out = nn.Linear(net["hidden"], net["weight_dim"])
        self.register_buffer("log_sigma", torch.zeros(net["weight_dim"]))
        _weight_buffers(self, net["weight_dim"])

    def forward(self, images, onehot):
        return self.out(self.embedding(images, onehot))

    @torch.no_grad()
    def sample(self, image, task, n=1, **_ignored):
        x = self.preprocess(image)
        w = _denormalize(self.forward(x, self.onehot(task, x.shape[0])), self)
        return w.repeat_interleave(n, 0).to(torch.float64).numpy()


class LnNet(Model):
    """The localization network: objectness logits, their soft-argmax the goal."""

    def __init__(self, net, config):
        super().__init__(net, config)
        ch, k = net["channels"], net["num_classes"]
        self.trunk = ConvTrunk(ch)
        self.conv1 = nn.Conv2d(ch + k, ch, 3, padding=1)
        self.conv2 = nn.Conv2d(ch, ch, 3, padding=1)
        self.head = nn.Conv2d(ch, 1, 1)
        self.sas = SpatialSoftArgmax()

    def forward(self, images, onehot):
        f = torch.relu(task_conv(self.conv1, self.trunk(images), onehot))
        f = self.head(torch.relu(self.conv2(f)))
        return F.interpolate(f, size=(images.shape[2], images.shape[3]), mode="bilinear",
                             align_corners=False)

    def locate(self, logits):
        return self.sas(logits).squeeze(1)

    @torch.no_grad()
    def localize(self, image, task):
        """images x 2 goal pixels (u, v) in each image's own pixel coordinates, as the C++
        Predictor::localize_pixels (to lift one to the table: the camera and config's
        grasp_height)."""
        x = self.preprocess(image)
        loc = self.locate(self.forward(x, self.onehot(task, x.shape[0])))
        return self.source_pixels(loc, image).numpy()

    def source_pixels(self, loc, image):
        """The soft-argmax's (x, y) in [-1, 1] -> pixels (u, v) of the image it was resized from
        (the C++ to_source_pixel), float64."""
        a = image if isinstance(image, torch.Tensor) and image.is_floating_point() \
            else np.asarray(image)
        src_h, src_w = (a.shape[-3], a.shape[-2]) if isinstance(a, np.ndarray) else \
            (self.height, self.width)
        loc = loc.to(torch.float64)
        w, h = self.width, self.height
        u = 0.5 * (loc[:, 0] + 1.0) * (w - 1) if w > 1 else torch.zeros_like(loc[:, 0])
        v = 0.5 * (loc[:, 1] + 1.0) * (h - 1) if h > 1 else torch.zeros_like(loc[:, 1])
        return torch.stack([(u + 0.5) * src_w / w - 0.5, (v + 0.5) * src_h / h - 0.5], 1)

    def grasp_heights(self):
        return [float(x) for x in self.config["grasp_height"].split(",")]


class PerceptionNet(LnNet):
    """The grasp perception: the LN's layers with a 4-map head — objectness, the target's yaw as
    (cos k*theta, sin k*theta) per pixel, the neighbours' logits — upsampled to the input size."""

    def __init__(self, net, config):
        super().__init__(net, config)
        self.head = nn.Conv2d(net["channels"], 4, 1)

    def locate(self, maps):
        return self.sas(maps[:, 0:1]).squeeze(1)

    @staticmethod
    def yaw(maps):
        b = maps.shape[0]
        attention = torch.softmax(maps[:, 0:1].reshape(b, 1, -1), 2)
        return (maps[:, 1:3].reshape(b, 2, -1) * attention).sum(2)

    @torch.no_grad()
    def readout(self, image, task):
        """images x 4: the objectness soft-argmax pixel (u, v) in each image's own pixels and the
        attended (cos k*theta, sin k*theta), as the C++ Predictor::perception_readout; the
        target's yaw is atan2(sin, cos) / k, k its shape's symmetry order."""
        x = self.preprocess(image)
        maps = self.forward(x, self.onehot(task, x.shape[0]))
        pixels = self.source_pixels(self.locate(maps), image)
        return torch.cat([pixels, self.yaw(maps).to(torch.float64)], 1).numpy()


_KINDS = {"cmp": CmpNet, "nn": NnNet, "ln": LnNet, "perception": PerceptionNet}


def _files(path):
    path = os.fspath(path)
    if not os.path.exists(path):
        raise ModelError("%s does not exist; export a model with `cmpflow export model "
                         "RUN_DIR/NODE --out DIR`" % path)
    if os.path.isdir(path):
        return os.path.join(path, "model.json"), os.path.join(path, "model.pt")
    if path.endswith(".json"):
        return path, os.path.join(os.path.dirname(path), "model.pt")
    if path.endswith(".pt"):
        return os.path.join(os.path.dirname(path), "model.json"), path
    raise ModelError("%s is not a model export (a folder with model.json and model.pt, written by "
                     "`cmpflow export model`)" % path)


def _read_config(json_path):
    if not os.path.exists(json_path):
        raise ModelError("%s does not exist; export the model with `cmpflow export model "
                         "RUN_DIR/NODE --out DIR`" % json_path)
    try:
        with open(json_path, encoding="utf-8") as f:
            meta = json.load(f)
    except (ValueError, UnicodeDecodeError) as e:
        raise ModelError("%s is not valid JSON (%s); export the model again" % (json_path, e)) \
            from e
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise ModelError("%s is not a cmpflow model export (no format '%s')" % (json_path, FORMAT))
    if meta.get("version") != VERSION:
        raise ModelError("%s has export version %s, this reader reads version %d; export the model "
                         "again with this cmpflow" % (json_path, meta.get("version"), VERSION))
    kind = meta.get("net", {}).get("kind")
    if kind not in _KINDS:
        raise ModelError("%s has model kind %r; expected one of: cmp, nn, ln, perception"
                         % (json_path, kind))
    return meta


def load(path):
    """The exported model at ``path`` (its folder, its model.json or its model.pt) as a
    ``torch.nn.Module`` in eval mode (CmpNet, NnNet, LnNet or PerceptionNet). Raises ``cmpflow.ModelError``
    naming the file for a missing, truncated or foreign export, another version, or tensors that
    are not the ones its config implies."""
    json_path, pt_path = _files(path)
    meta = _read_config(json_path)
    if not os.path.exists(pt_path):
        raise ModelError("%s does not exist (its model.json is there); export the model again"
                         % pt_path)
    try:
        tensors = torch.load(pt_path, map_location="cpu")
    except Exception as e:  # torch raises RuntimeError, pickle errors, EOFError, zipfile errors
        raise ModelError("%s is truncated or not a torch file (%s: %s); export the model again"
                         % (pt_path, type(e).__name__, str(e)[:160])) from e
    if not isinstance(tensors, dict) or not all(isinstance(v, torch.Tensor)
                                                for v in tensors.values()):
        raise ModelError("%s does not hold a dict of named tensors" % pt_path)
    model = _KINDS[meta["net"]["kind"]](meta["net"], meta.get("config", {}))
    expected = model.state_dict()
    missing = sorted(set(expected) - set(tensors))
    extra = sorted(set(tensors) - set(expected))
    if missing or extra:
        raise ModelError("%s does not hold the tensors of a %s network of its config: missing %s, "
                         "unexpected %s" % (pt_path, model.kind, missing[:5], extra[:5]))
    for name, t in tensors.items():
        if tuple(t.shape) != tuple(expected[name].shape):
            raise ModelError("%s: tensor '%s' has shape %s, its config implies %s"
                             % (pt_path, name, list(t.shape), list(expected[name].shape)))
    model.load_state_dict(tensors, strict=True)
    model.source = os.path.abspath(pt_path)
    return model.eval()

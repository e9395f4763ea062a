#!/usr/bin/env python3
"""Python PyTorch peers of cmpflow's four network kinds at their Table 2 shape, for the training
ratio of train_vs_peer.sh (docs/benchmarks.md, "Training against Python PyTorch").

Plain PyTorch (Debian's python3-torch 1.13: the same ATen, oneDNN and BLAS as Debian's libtorch),
written the way a PyTorch user writes these networks: NCHW tensors already in memory (our side
includes its whole data path), the same layers, batch, optimiser (Adam, lr 1e-3) and losses as
plugins/learning/src/networks.cpp and training.cpp:

  cmp        CMP, the context net (trunk conv 5x5/2 + 3x3/2, the one-hot tiled into conv 3x3 x2,
             spatial soft-argmax, FC 128 x2), encoder, learned prior, decoder; negative ELBO
             with the fixed training sigma; --gsnn g adds the GSNN term (CMP - LN: 0.3)
  cmp-nosas  the same with the last feature map flattened into FC 1 (CMP - SAS - LN, gsnn 0.5)
  nn         the context net + a linear head, MSE
  ln         the LN: trunk, the one-hot tiled into conv 3x3 x2, a 1x1 head, bilinear upsampling
             to the input size; BCE with a positive weight + 100 x the soft-argmax error

--trunk: as in Table 2, the cmp and nn models' trunk is a frozen copy of the LN's (no gradient).
Times `--steps` optimiser steps of `--batch` demonstrations after one warm-up pass, best of
`--repeats`; prints one JSON line.
  torch_peers.py cmp --size 96 --threads 1 --trunk
"""
import argparse
import json
import time

import torch
import torch.nn as nn
import torch.nn.functional as F

p = argparse.ArgumentParser()
p.add_argument("kind", choices=["cmp", "cmp-nosas", "nn", "ln"])
p.add_argument("--threads", type=int, default=1)
p.add_argument("--size", type=int, default=96)
p.add_argument("--channels", type=int, default=32)
p.add_argument("--batch", type=int, default=64)
p.add_argument("--steps", type=int, default=16)
p.add_argument("--repeats", type=int, default=3)
p.add_argument("--classes", type=int, default=9)
p.add_argument("--weights", type=int, default=45)
p.add_argument("--latent", type=int, default=16)
p.add_argument("--hidden", type=int, default=128)
p.add_argument("--gsnn", type=float, default=None)
p.add_argument("--trunk", action="store_true")
a = p.parse_args()
torch.set_num_threads(a.threads)
torch.manual_seed(0)
K, CH, H, L, W = a.classes, a.channels, a.hidden, a.latent, a.weights
gsnn = a.gsnn if a.gsnn is not None else (0.5 if a.kind == "cmp-nosas" else 0.0)
SIGMA = 0.2


class SAS(nn.Module):
    def __init__(self):
        super().__init__()
        self.log_t = nn.Parameter(torch.zeros(1))

    def forward(self, x):
        b, c, h, w = x.shape
        s = F.softmax((x / self.log_t.exp()).reshape(b, c, h * w), -1).reshape(b, c, h, w)
        xs = torch.linspace(-1, 1, w)
        ys = torch.linspace(-1, 1, h)
        return torch.stack([(s.sum(2) * xs).sum(-1), (s.sum(3) * ys).sum(-1)], -1)


class Trunk(nn.Module):
    def __init__(self):
        super().__init__()
        self.c1 = nn.Conv2d(3, CH, 5, 2, 2)
        self.c2 = nn.Conv2d(CH, CH, 3, 2, 1)

    def forward(self, x):
        return F.relu(self.c2(F.relu(self.c1(x))))


def tiled(f, onehot):
    return torch.cat([f, onehot[:, :, None, None].expand(-1, -1, f.shape[2], f.shape[3])], 1)


class Context(nn.Module):
    def __init__(self, sas):
        super().__init__()
        self.trunk = Trunk()
        self.c3 = nn.Conv2d(CH + K, CH, 3, 1, 1)
        self.c4 = nn.Conv2d(CH, CH, 3, 1, 1)
        self.sas = SAS() if sas else None
        m = (a.size + 3) // 4
        self.fc1 = nn.Linear((2 * CH if sas else CH * m * m) + K, H)
        self.fc2 = nn.Linear(H, H)

    def forward(self, img, onehot):
        f = F.relu(self.c4(F.relu(self.c3(tiled(self.trunk(img), onehot)))))
        f = self.sas(f).flatten(1) if self.sas is not None else f.flatten(1)
        return F.relu(self.fc2(F.relu(self.fc1(torch.cat([f, onehot], 1)))))


def log_normal(x, mean, logvar):
    return -0.5 * (((x - mean) ** 2) / logvar.exp() + logvar + 1.8378770664093453).sum(1)


class Cmp(nn.Module):
    def __init__(self, sas):
        super().__init__()
        self.ctx = Context(sas)
        self.enc = nn.Sequential(nn.Linear(H + W, H), nn.ReLU(), nn.Linear(H, 2 * L))
        self.prior = nn.Sequential(nn.Linear(H, H), nn.ReLU(), nn.Linear(H, 2 * L))
        self.dec = nn.Sequential(nn.Linear(H + L, H), nn.ReLU(), nn.Linear(H, H), nn.ReLU(),
                                 nn.Linear(H, W))

    def loss(self, img, onehot, wt, _mask, _goal):
        h = self.ctx(img, onehot)
        qm, qlv = self.enc(torch.cat([h, wt], 1)).chunk(2, 1)
        pm, plv = self.prior(h).chunk(2, 1)
        qlv, plv = qlv.clamp(-12, 6), plv.clamp(-12, 6)
        z = qm + (0.5 * qlv).exp() * torch.randn_like(qm)
        dec = self.dec(torch.cat([h, z], 1))
        logvar = torch.full_like(dec, 2.0 * torch.log(torch.tensor(SIGMA)).item())
        kl = 0.5 * (plv - qlv + (qlv.exp() + (qm - pm) ** 2) / plv.exp() - 1).sum(1)
        loss = (-log_normal(wt, dec, logvar) + kl).mean() / W
        if gsnn > 0:
            zp = pm + (0.5 * plv).exp() * torch.randn_like(pm)
            dec_p = self.dec(torch.cat([h, zp], 1))
            loss = (1 - gsnn) * loss + gsnn * (-log_normal(wt, dec_p, logvar)).mean() / W
        return loss


class Nn(nn.Module):
    def __init__(self):
        super().__init__()
        self.ctx = Context(True)
        self.out = nn.Linear(H, W)

    def loss(self, img, onehot, wt, _mask, _goal):
        return ((self.out(self.ctx(img, onehot)) - wt) ** 2).mean()


class Ln(nn.Module):
    def __init__(self):
        super().__init__()
        self.trunk = Trunk()
        self.c1 = nn.Conv2d(CH + K, CH, 3, 1, 1)
        self.c2 = nn.Conv2d(CH, CH, 3, 1, 1)
        self.head = nn.Conv2d(CH, 1, 1)
        self.sas = SAS()
        self.pos_weight = torch.full((1,), 30.0)

    def loss(self, img, onehot, _wt, mask, goal):
        f = F.relu(self.c1(tiled(self.trunk(img), onehot)))
        logits = F.interpolate(self.head(F.relu(self.c2(f))), size=img.shape[2:], mode="bilinear",
                               align_corners=False)
        loss = F.binary_cross_entropy_with_logits(logits, mask, pos_weight=self.pos_weight)
        return loss + 100.0 * ((self.sas(logits).squeeze(1) - goal) ** 2).sum(1).mean()


net = {"cmp": lambda: Cmp(True), "cmp-nosas": lambda: Cmp(False), "nn": Nn, "ln": Ln}[a.kind]()
if a.trunk and a.kind != "ln":
    for q in net.ctx.trunk.parameters():
        q.requires_grad_(False)
opt = torch.optim.Adam([q for q in net.parameters() if q.requires_grad], 1e-3)
n = a.batch * a.steps
imgs = torch.rand(n, 3, a.size, a.size) - 0.5
tasks = F.one_hot(torch.randint(0, K, (n,)), K).float()
ws = torch.randn(n, W)
masks = (torch.rand(n, 1, a.size, a.size) < 0.03).float()
goals = torch.rand(n, 2) * 1.4 - 0.7


def epoch():
    for i in range(a.steps):
        s = slice(i * a.batch, (i + 1) * a.batch)
        opt.zero_grad()
        net.loss(imgs[s], tasks[s], ws[s], masks[s], goals[s]).backward()
        opt.step()


epoch()  # warm-up
best = 0.0
for _ in range(a.repeats):
    t0 = time.perf_counter()
    epoch()
    best = max(best, n / (time.perf_counter() - t0))
print(json.dumps({"side": "python-pytorch", "kind": a.kind, "torch": torch.__version__,
                  "threads": a.threads, "size": a.size, "trunk": a.trunk,
                  "demos_per_s": round(best, 1)}))

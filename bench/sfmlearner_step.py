#!/usr/bin/env python3
"""One training step of SfmLearner-Pytorch (ClementPinard), the peer of `idvo train --preset
sfmlearner`: its DispNetS and PoseExpNet, its loss functions and train.py's step (forward,
photometric reconstruction at 4 scales, explainability and smoothness losses, backward, Adam)
on random tensors.

    sfmlearner_step.py PEER_REPO [--batch 4] [--width 416] [--height 128] [--frames 3]
                       [--iterations 3] [--threads 2] [--mask-weight 0.2] [--smooth-weight 0.5]

--infer times the forward passes in eval mode without gradients instead: DispNetS images/s and
PoseExpNet windows/s at batch --batch.
PEER_REPO is a checkout of the peer (bench/peers.sh fetches it; nothing of it is copied here).
The weights default to the sfmlearner preset's (mask 0.2, smoothness 0.5; train.py's defaults are
0 and 0.1). One untimed warm-up step, then ITERATIONS timed ones; prints one JSON line with the
median and every step's seconds and the peak RSS. Debian's python3-torch (1.13) only.
"""
import argparse
import json
import resource
import statistics
import sys
import time


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("repo")
    parser.add_argument("--batch", type=int, default=4)
    parser.add_argument("--width", type=int, default=416)
    parser.add_argument("--height", type=int, default=128)
    parser.add_argument("--frames", type=int, default=3)
    parser.add_argument("--iterations", type=int, default=3)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--mask-weight", type=float, default=0.2)
    parser.add_argument("--smooth-weight", type=float, default=0.5)
    parser.add_argument("--infer", action="store_true",
                        help="time the networks' forward passes in eval mode instead")
    args = parser.parse_args()
    sys.path.insert(0, args.repo)
    import torch
    from loss_functions import explainability_loss, photometric_reconstruction_loss, smooth_loss
    from models import DispNetS, PoseExpNet

    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    refs = args.frames - 1
    disp_net = DispNetS()
    pose_exp_net = PoseExpNet(nb_ref_imgs=refs, output_exp=args.mask_weight > 0)
    disp_net.init_weights()
    pose_exp_net.init_weights()
    disp_net.train()
    pose_exp_net.train()
    params = [{"params": disp_net.parameters(), "lr": 2e-4},
              {"params": pose_exp_net.parameters(), "lr": 2e-4}]
    optimizer = torch.optim.Adam(params, betas=(0.9, 0.999), weight_decay=0)
    b, h, w = args.batch, args.height, args.width
    tgt_img = torch.rand(b, 3, h, w) * 2 - 1
    ref_imgs = [torch.rand(b, 3, h, w) * 2 - 1 for _ in range(refs)]
    intrinsics = torch.tensor([[w / 2.0, 0, w / 2.0], [0, w / 2.0, h / 2.0], [0, 0, 1]])
    intrinsics = intrinsics.expand(b, 3, 3).contiguous()

    if args.infer:
        disp_net.eval()
        pose_exp_net.eval()

        def timed(work, repeats=3):
            work()
            t0 = time.perf_counter()
            for _ in range(repeats):
                work()
            return (time.perf_counter() - t0) / repeats

        with torch.no_grad():
            depth_s = timed(lambda: disp_net(tgt_img))
            pose_s = timed(lambda: pose_exp_net(tgt_img, ref_imgs))
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(json.dumps({"depth_images_per_s": b / depth_s, "pose_windows_per_s": b / pose_s,
                          "peak_rss_mb": peak, "threads": args.threads}))
        return

    def step():
        disparities = disp_net(tgt_img)
        depth = [1 / disp for disp in disparities]
        explainability_mask, pose = pose_exp_net(tgt_img, ref_imgs)
        loss_1, _, _ = photometric_reconstruction_loss(tgt_img, ref_imgs, intrinsics, depth,
                                                       explainability_mask, pose, "euler",
                                                       "zeros")
        loss_2 = explainability_loss(explainability_mask) if args.mask_weight > 0 else 0
        loss_3 = smooth_loss(depth)
        loss = loss_1 + args.mask_weight * loss_2 + args.smooth_weight * loss_3
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        return loss.item()

    step()
    seconds = []
    for _ in range(args.iterations):
        t0 = time.perf_counter()
        step()
        seconds.append(time.perf_counter() - t0)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps({"median_s": statistics.median(seconds), "seconds": seconds,
                      "peak_rss_mb": peak, "threads": args.threads}))


if __name__ == "__main__":
    main()

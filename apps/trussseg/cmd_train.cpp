// trussseg train: the command line of training. The training itself runs in the learned-methods
// plugin (learn/train.cpp), loaded only once the options are parsed and checked by CLI11.
#include <cstdlib>
#include <memory>

#include "commands.hpp"
#include "learn_plugin.hpp"
#include "rank_launcher.hpp"

namespace trussseg::cli {

void add_train_command(CLI::App& app) {
  auto args = std::make_shared<TrainRequest>();
  auto* cmd = app.add_subcommand(
      "train",
      "Train a learned segmenter (PointNet, PointNet++, MinkUNet34C, Point Transformer V3) on labelled PCD scans");
  cmd->add_option("--model", args->model, "pointnet | pointnet2 | minkunet34c | ptv3")->required();
  cmd->add_option("--features", args->features, "input features from V (xyz), N (normal), C (curvature)")
      ->capture_default_str();
  cmd->add_option("--data", args->data, "directories of labelled PCD scans (their scans in order, as one set)")
      ->required();
  add_out_option(*cmd, args->out, "model directory to write (required unless --bench-steps)");
  cmd->add_option("--label-field", args->label_field, "label field (> 0 = structure)")->capture_default_str();
  cmd->add_option("--val-split", args->val_split, "fraction of scans held out for validation")->capture_default_str();
  cmd->add_option("--epochs", args->opt.epochs, "maximum epochs (early stopping after 10 without improvement)")
      ->capture_default_str();
  cmd->add_option("--batch", args->opt.batch, "scans per optimiser step")->capture_default_str();
  cmd->add_option("--bn-scans", args->opt.batchnorm_scans,
                  "minkunet34c, ptv3: before each validation, recompute the BatchNorm statistics over this many whole "
                  "training scans with the current weights (0 = the training steps' running averages)")
      ->capture_default_str();
  cmd->add_option("--samples-per-scan", args->opt.samples_per_scan,
                  "training samples (blocks with --block, else point samples) drawn from each scan per epoch")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--votes", args->opt.votes,
                  "passes averaged when the best weights score the validation scans for the thresholds; becomes "
                  "the model's default at inference (see segment --votes)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--points", args->opt.points,
                  "points per scan fed to the network (minkunet34c: at most this many of each crop or scan, "
                  "default all)")
      ->capture_default_str();
  cmd->add_option("--block", args->block,
                  "side in metres of the square columns fed to the network instead of whole scans (0 = whole "
                  "scans; --points then counts per block; minkunet34c: training crops only, inference sees "
                  "whole scans)")
      ->capture_default_str();
  cmd->add_option("--voxel", args->voxel, "minkunet34c, ptv3: voxel (grid cell) side in metres")->capture_default_str();
  cmd->add_option("--lr", args->opt.lr, "Adam's initial learning rate (ptv3: AdamW's one-cycle peak, default 0.002)")
      ->capture_default_str();
  cmd->add_flag("--small", args->small,
                "ptv3: the CPU-sized configuration (docs/results/ptv3.md) instead of the paper's");
  cmd->add_option("--early-stop", args->opt.early_stop, "epochs without validation improvement before stopping")
      ->capture_default_str();
  cmd->add_option("--jitter", args->opt.jitter, "augmentation: coordinate noise sigma in metres (0 = off)")
      ->capture_default_str();
  cmd->add_flag("--no-rotate", args->no_rotate, "augmentation: no random rotation about the vertical axis");
  cmd->add_option("--radius-scale", args->radius_scale, "pointnet2: multiplies the ball radii 0.1/0.2/0.4/0.8 m")
      ->capture_default_str();
  cmd->add_option("--normals-k", args->normals_k, "neighbours for normals and curvature")->capture_default_str();
  cmd->add_option("--max-scans", args->max_scans,
                  "use only the first N scans of --data, all directories together (0 = all)")
      ->capture_default_str();
  cmd->add_option("--device", args->opt.device, "cpu | cuda | cuda:N")->capture_default_str();
  cmd->add_option("--precision", args->opt.precision,
                  "fp32 | bf16 matrix products (bf16: fp32 master weights, statistics, loss and accumulation); "
                  "recorded as the model's default at inference")
      ->capture_default_str();
  cmd->add_option("--threads", args->threads, "libtorch threads (0 = one per core)")->capture_default_str();
  cmd->add_option("--seed", args->opt.seed, "seed of weights, split, sampling and augmentation")->capture_default_str();
  cmd->add_flag("--resume", args->opt.resume,
                "continue an interrupted training in --out, with its own architecture, sample size, normals "
                "and base model (run.json there); the other training options must be as before");
  cmd->add_option(
      "--init", args->init,
      "fine-tune: start from the weights of this trained model directory "
      "(same --model and --features; its architecture and normals are kept, and its sample size and block unless "
      "--points or --block is given)");
  cmd->add_option("--snapshot", args->snapshot,
                  "with --resume: write the unfinished run's best weights so far as a complete model directory "
                  "(thresholds from its validation split), train nothing; the run is only read")
      ->type_name("DIR");
  cmd->add_option("--weights", args->weights,
                  "fp32 | bf16 storage of the model's weights (bf16: half the size, computed in fp32 again)")
      ->capture_default_str();
  cmd->add_option("--bench-steps", args->bench_steps,
                  "time N optimiser steps (after one warm-up) on the scans of --data, print their latency and the "
                  "peak memory, write nothing (Table 4; with --init the model's own architecture, points and block)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--world-size", args->opt.world_size,
                  "data-parallel training: ranks in all (each reads its shard of the training scans; gradients are "
                  "averaged over the ranks; rank 0 writes -o)")
      ->capture_default_str();
  cmd->add_option("--rank", args->opt.rank, "this process's rank, 0 to --world-size - 1")->capture_default_str();
  cmd->add_option("--master", args->opt.master, "HOST:PORT where rank 0 listens and the ranks meet")
      ->capture_default_str();
  cmd->add_option("--dist-timeout", args->opt.dist_timeout,
                  "seconds a rank waits for the others (meeting, each all-reduce) before it stops the run")
      ->capture_default_str();
  auto nproc = std::make_shared<int>(0);
  cmd->add_option("--nproc", *nproc, "start this many local ranks of this command (loopback; --threads: cores / N unless given) and wait for them");
  cmd->callback([args, cmd, nproc] {
    if (args->bench_steps > 0 && (args->opt.world_size > 1 || *nproc > 0))
      throw InputError("--bench-steps: not with --world-size or --nproc (it times one process's steps)");
    if (*nproc > 0) {
      if (cmd->count("--world-size") || cmd->count("--rank"))
        throw InputError("--nproc: not with --world-size or --rank (it sets them for each rank)");
      std::exit(launch_local_ranks(*nproc, cmd->count("--master") ? args->opt.master : ""));
    }
    args->points_given = cmd->count("--points") > 0;
    args->block_given = cmd->count("--block") > 0;
    args->lr_given = cmd->count("--lr") > 0;
    for (const char* name : {"--points", "--block", "--voxel", "--small", "--radius-scale", "--normals-k"})
      if (args->shape_option_given.empty() && cmd->count(name) > 0) args->shape_option_given = name;
    learn_plugin("train").run_train(*args);
  });
}

}  // namespace trussseg::cli

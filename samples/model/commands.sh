#!/bin/sh
# How the shipped models were made (2026-12-16, on the shared 2-core machine; each block
# says when and from which build; 5f36dfb's split file puts the same scenes on each side as
# the one before it, since INTERACTION EP0 already fell to validation): every run trains on the
# `train` scenes of samples/splits/shared_data.json and validates on the others; the model
# file is the validated epoch with the lowest validation minFDE6 (the logs' model_epoch).
# Run from the repository root after building, with ../shared/data beside the checkout.
set -e
P=build/bin/prime
mkdir -p /tmp/m

# Argoverse 1 setting (2 s + 3 s): PRIME on two Gloo ranks of one thread, remade
# 2026-12-16 17:33-18:00 UTC (27.5 min, load 5-6) from a build of 6e26919 with the architecture's
# defaults of that commit's successor: model.step_norm=0 (no per-step GroupNorm, so the
# encoders see their inputs' scale) and model.candidate_summary=1; 12 epochs, the file is
# epoch 8 (lowest validation minFDE6). The regressor on one rank (20 epochs, 33 min,
# 2026-12-16 12:26-13:31 UTC, from a build of 4c02fc1; 5f36dfb's split file puts the same
# scenes on each side).
for r in 0 1; do
  WORLD_SIZE=2 RANK=$r MASTER_ADDR=127.0.0.1 MASTER_PORT=29521 \
    $P train --data ../shared/data --split train --epochs 12 --out /tmp/m/prime.pt \
      --param model.step_norm=0 --param model.candidate_summary=1 \
      --param train.batch=16 --param train.lr_step_epochs=8 --param train.max_candidates=96 \
      --param train.keep_nearest=1 --validate-every 2 --resume --threads 1 --quiet &
done; wait
$P train --data ../shared/data --split train --epochs 20 --method regressor --out /tmp/m/regressor.pt \
  --param train.batch=16 --param train.lr_step_epochs=10 --param train.learning_rate=0.0005 --resume --threads 1 --quiet

# prime_seed2.pt: the same av1 recipe with train.seed=2 (its other initialisation, shuffling
# and augmentation), made 2026-12-17 03:27-03:58 UTC (31 min, load 2-4) from a build of
# a6b4aaa on today's candidates; the file is epoch 6 (lowest validation minFDE6). Not a
# default: it is the second member of the ensemble `--model
# samples/model/prime.pt+samples/model/prime_seed2.pt` (README, Evaluation, "Ensembles").
for r in 0 1; do
  WORLD_SIZE=2 RANK=$r MASTER_ADDR=127.0.0.1 MASTER_PORT=29591 \
    $P train --data ../shared/data --split train --epochs 12 --out /tmp/m/prime_seed2.pt \
      --log /tmp/m/prime_seed2_training_log.json --param train.seed=2 \
      --param model.step_norm=0 --param model.candidate_summary=1 \
      --param train.batch=16 --param train.lr_step_epochs=8 --param train.max_candidates=96 \
      --param train.keep_nearest=1 --validate-every 2 --resume --threads 1 --quiet &
done; wait

# Argoverse 2 setting (5 s + 6 s), made 2026-12-16 18:01-18:12 UTC (10 min, load 6) from the
# same build: PRIME fine-tuned from the av1 model above (--init-from; trained from scratch
# on these 996 windows it stayed near uniform), 8 epochs on two ranks, the file is epoch 4;
# windows every 0.5 s (sample.stride_s) for more samples of the few recordings long
# enough; tau scaled with the horizon (Dist sums 60 steps, not 30).
for r in 0 1; do
  WORLD_SIZE=2 RANK=$r MASTER_ADDR=127.0.0.1 MASTER_PORT=29522 \
    $P train --data ../shared/data --setting av2 --split train --epochs 8 --init-from /tmp/m/prime.pt \
      --out /tmp/m/prime_av2.pt --log /tmp/m/prime_av2_training_log.json \
      --param model.step_norm=0 --param model.candidate_summary=1 \
      --param train.batch=8 --param train.lr_step_epochs=6 --param train.learning_rate=0.0005 \
      --param train.max_candidates=64 --param train.keep_nearest=1 --param train.tau=20 --param sample.stride_s=0.5 \
      --validate-every 4 --resume --threads 1 --quiet &
done; wait
# regressor_av2.pt is an earlier session's (its log holds its command). Retrained here on the
# same 0.5 s windows (20 epochs, epoch 8 chosen) it scored MR6 0.781 / minFDE6 6.96 / minFDE1
# 23.0 on the validation side against the shipped one's 0.732 / 7.29 / 14.0, and was not shipped.

# INTERACTION setting (1 s + 3 s), trained WITHOUT the INTERACTION recording (EP0 stays
# unseen for `prime eval --setting interaction`), on the first 24 scenes of each folder: a
# small run (516 training samples, 4 epochs), made so that setting has a model at all
# (12:26-13:31 UTC, build of 4c02fc1, with the per-step norm and no candidate summary).
$P train --data ../shared/data/av2,../shared/data/commonroad --setting interaction --split train --limit-scenes 24 \
  --epochs 4 --out /tmp/m/prime_interaction.pt --param model.step_norm=1 --param model.candidate_summary=0 --log /tmp/m/prime_interaction_training_log.json \
  --param train.batch=16 --param train.lr_step_epochs=3 --param train.max_candidates=96 --param train.keep_nearest=1 \
  --validate-every 2 --resume --threads 1 --quiet

# Training curves beside each log (LOG.json -> LOG.svg): `prime train` draws them itself after
# every epoch since 2026-12-16 23:30 UTC; these logs predate that, so they were drawn from
# the logs with the same code:
for pair in training_log:prime prime_av2_training_log:prime_av2 prime_interaction_training_log:prime_interaction \
            regressor_training_log:regressor regressor_av2_training_log:regressor_av2; do
  log=${pair%%:*}; name=${pair##*:}
  $P experiment curves --logs samples/model/$log.json --names $name --out /tmp/m/curves_$name && cp /tmp/m/curves_$name/curves.svg samples/model/$log.svg
done

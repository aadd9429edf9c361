#!/bin/sh
# How the shipped models were made (2026-12-16, 12:26-13:31 UTC, on the shared 2-core
# machine at load 5-24, from a build of 4c02fc1; 5f36dfb's split file puts the same scenes
# on each side, since INTERACTION EP0 already fell to validation): every run trains on the
# `train` scenes of samples/splits/shared_data.json and validates on the others; the model
# file is the validated epoch with the lowest validation minFDE6 (the logs' model_epoch).
# Run from the repository root after building, with ../shared/data beside the checkout.
set -e
P=build/bin/prime
mkdir -p /tmp/m

# Argoverse 1 setting (2 s + 3 s): PRIME on two Gloo ranks of one thread (12 epochs, 1.1 h
# wall while the machine was shared), the regressor on one (20 epochs, 33 min).
for r in 0 1; do
  WORLD_SIZE=2 RANK=$r MASTER_ADDR=127.0.0.1 MASTER_PORT=29521 \
    $P train --data ../shared/data --split train --epochs 12 --out /tmp/m/prime.pt \
      --param train.batch=16 --param train.lr_step_epochs=8 --param train.max_candidates=96 \
      --param train.keep_nearest=1 --validate-every 2 --resume --threads 1 --quiet &
done; wait
$P train --data ../shared/data --split train --epochs 20 --method regressor --out /tmp/m/regressor.pt \
  --param train.batch=16 --param train.lr_step_epochs=10 --param train.learning_rate=0.0005 --resume --threads 1 --quiet

# Argoverse 2 setting: prime_av2.pt and regressor_av2.pt are last session's (their logs
# hold their commands). Retrained here on the same split (531 samples, 8 and 20 epochs,
# keep_nearest 1) they were no better on its validation side (PRIME MR6 0.834 / minFDE6
# 16.6 against 0.814 / 15.8; regressor 0.787 / 6.81 against 0.732 / 7.29) and were not shipped.

# INTERACTION setting (1 s + 3 s), trained WITHOUT the INTERACTION recording (EP0 stays
# unseen for `prime eval --setting interaction`), on the first 24 scenes of each folder: a
# small run (516 training samples, 4 epochs), made so that setting has a model at all.
$P train --data ../shared/data/av2,../shared/data/commonroad --setting interaction --split train --limit-scenes 24 \
  --epochs 4 --out /tmp/m/prime_interaction.pt --log /tmp/m/prime_interaction_training_log.json \
  --param train.batch=16 --param train.lr_step_epochs=3 --param train.max_candidates=96 --param train.keep_nearest=1 \
  --validate-every 2 --resume --threads 1 --quiet

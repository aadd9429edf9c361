#!/bin/sh
# The paper's ablation (Table 3) with the shipped recipe: each variant is the shipped av1
# run's first 8 epochs (lr 1e-3 throughout) with model.use_f2f / model.use_frenet switched,
# two Gloo ranks, the whole `train` split of samples/splits/shared_data.json; Base twice
# (train.seed 1 and 2) to show how far two runs of one recipe land apart. The full model is
# samples/model/prime.pt (its run's epoch 8). Trained on the shared 2-core machine,
# 2026-12-16 19:50-21:32 UTC (+SD, +F2F, Base) and 23:25-23:53 UTC (Base, seed 2), all from
# one build and one feature cache, i.e. on the candidate sets of the generator before the
# Hermite reference positions and the chord-length audit (as the shipped model was); scored
# below on the `val` split with this commit's generator and selection. ablation.json,
# ablation.svg and table.txt were scored again 2026-12-17 02:00 UTC with the mode
# probabilities' fitted powers, the defaults since dd1607b (predict.mass_power 0.89,
# predict.spread_power 0.85; the scoring at 1, 0 is in git at 3443142). Made samples/model/ablation/
# (ablation.json, ablation.svg, curves.json, curves.svg). The models stay outside the
# repository, in ablation/ at its root. Run from the repository root after building.
set -e
P=build/bin/prime
mkdir -p ablation
train_variant() {  # name use_f2f use_frenet seed port
  for r in 0 1; do
    WORLD_SIZE=2 RANK=$r MASTER_ADDR=127.0.0.1 MASTER_PORT=$5 \
      $P train --data ../shared/data --split train --epochs 8 --out ablation/$1.pt --log ablation/$1_log.json \
        --param model.use_f2f=$2 --param model.use_frenet=$3 --param train.seed=$4 --param model.step_norm=0 \
        --param train.batch=16 --param train.lr_step_epochs=8 --param train.max_candidates=96 \
        --param train.keep_nearest=1 --validate-every 2 --resume --threads 1 --quiet &
  done; wait
}
train_variant sd 0 1 1 29541
train_variant f2f 1 0 1 29542
train_variant base 0 0 1 29543
train_variant base_s2 0 0 2 29571
$P experiment ablation --data ../shared/data --split val \
  --models ablation/base.pt,ablation/base_s2.pt,ablation/f2f.pt,ablation/sd.pt,samples/model/prime.pt \
  --out samples/model/ablation > samples/model/ablation/table.txt
$P experiment curves --logs ablation/base_log.json,ablation/base_s2_log.json,ablation/f2f_log.json,ablation/sd_log.json,samples/model/training_log.json \
  --names Base,Base-seed2,+F2F,+SD,full --out samples/model/ablation
# The same variants against Base instead of the full model (no full model in the list, so the
# last one is the reference): samples/model/ablation/against_base/, scored 2026-12-17
# about 06:20-06:41 UTC on one core beside a training run (the models were in /work/trainrun/abl).
mkdir -p samples/model/ablation/against_base
$P experiment ablation --data ../shared/data --split val \
  --models ablation/sd.pt,ablation/f2f.pt,ablation/base_s2.pt,ablation/base.pt \
  --out samples/model/ablation/against_base > samples/model/ablation/against_base/table.txt

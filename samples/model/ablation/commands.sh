#!/bin/sh
# Ablation, one recipe: a small net (hidden 32), 4 epochs, lr/10 after 3, train split of the
# urban sources (AV2, German recordings, INTERACTION); scored on their validation scenes.
# The four paper variants were trained when model.step_norm defaulted to 0; it is named here
# so the script reproduces them with today's default (1). Run on the shared 2-core machine at 10:02-10:15 UTC, 2026-12-16; made samples/model/ablation/.
cd "$(dirname "$0")/../../.."  # the repository root; the models go to ablation/ there
mkdir -p ablation
P=build/bin/prime
D=../shared/data/av2,../shared/data/commonroad/germany,../shared/data/interaction
common="--data $D --split train --epochs 4 --param train.batch=16 --param train.lr_step_epochs=3 --param train.max_candidates=48 --param model.hidden=32 --param model.conv_channels=16 --param model.mlp_hidden=64 --validate-every 4 --quiet --threads 1 --resume"
for v in "full model.use_f2f=1 model.use_frenet=1 model.step_norm=0" "full_stepnorm model.use_f2f=1 model.use_frenet=1 model.step_norm=1" "base model.use_f2f=0 model.use_frenet=0 model.step_norm=0" "sd model.use_f2f=0 model.use_frenet=1 model.step_norm=0" "f2f model.use_f2f=1 model.use_frenet=0 model.step_norm=0"; do
  set -- $v
  name=$1; shift
  extra=""
  for p in "$@"; do extra="$extra --param $p"; done
  echo "== $name $(date -u +%T)"
  $P train $common $extra --out ablation/$name.pt > ablation/$name.out 2>&1
  grep "^epoch\|parameters" ablation/$name.out | tail -n 2 | cut -c1-300
done
echo "== eval $(date -u +%T)"
$P experiment ablation --models ablation/base.pt,ablation/f2f.pt,ablation/sd.pt,ablation/full.pt,ablation/full_stepnorm.pt --data ../shared/data --scenes 0a1e6f0a-1817-4a98-b02e-db8c9327d151,DEU_AachenBendplatz-1_90_T-300,DR_USA_Intersection_EP0_000,adcf7d18-0510-35b0-a2fa-b4cea13a6d76 --out samples/model/ablation --json > samples/model/ablation.json 2> samples/model/ablation.err
echo "== done $(date -u +%T)"

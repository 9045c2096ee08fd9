"""Table I as a command: `paip gridtoponet-ablation --out DIR`.

For 4-16, 8-32 and 16-64: trainable parameters, one-thread inference time at 100 x 100 (the
production Predictor: frozen, channels_last), and held-out MSE / IoU on fresh maps of the
evaluation stream. By default it scores the shipped ablation weights (weights/ablation/), all
three trained with one budget (same seed, 700 steps of 16 maps, schedule: see each JSON), and adds
a row for the production 8-32 weights (2000 steps); `--train` retrains every configuration with
one budget first (minutes each on 2 cores).
Writes DIR/ablation.json (a list of rows {config, parameters, inference_ms, mse, iou, ...}) and
DIR/ablation.md (the table, beside the paper's numbers).
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import torch

from paip_mapping.evaluate import heldout_set, inference_times_ms, score, timing_summary
from paip_mapping.gridtoponet import (PAPER_INFERENCE_MS, PAPER_MSE, PAPER_PARAMETERS,
                                      parameter_count)
from paip_mapping.inference import default_weights, load_model
from paip_mapping.train import TrainSettings, train

CONFIGS = ('4-16', '8-32', '16-64')
ABLATION_EPOCHS = 35  # x 20 steps of 16 maps: the budget the shipped ablation weights had


def markdown_table(rows: list[dict]) -> str:
    """The ablation as a markdown table, with the paper's Table I beside it."""
    lines = ['| C_init-C_bot | weights | parameters (paper) | inference ms median / p99 (paper) '
             '| MSE (paper) | IoU |', '|---|---|---|---|---|---|']
    for r in rows:
        c = r['config']
        lines.append(f"| {c} | {r['budget']} | {r['parameters']:,} ({PAPER_PARAMETERS[c]:,}) | "
                     f"{r['inference_ms']:.2f} / {r['inference_p99_ms']:.2f} "
                     f"({PAPER_INFERENCE_MS[c]}) | {r['mse']:.4f} ({PAPER_MSE[c]}) | "
                     f"{r['iou']:.4f} |")
    return '\n'.join(lines) + '\n'


def main(argv: list[str] | None = None) -> int:
    """Entry point of `paip gridtoponet-ablation`."""
    parser = argparse.ArgumentParser(prog='paip gridtoponet-ablation', description=__doc__.split(
        '\n')[0])
    parser.add_argument('--out', type=Path, required=True, help='output folder')
    parser.add_argument('--seed', type=int, default=7, help='seed of the held-out maps')
    parser.add_argument('--maps', type=int, default=300, help='held-out maps per configuration')
    parser.add_argument('--runs', type=int, default=200, help='timed inference calls')
    parser.add_argument('--train', action='store_true',
                        help='retrain every configuration with the same budget first')
    parser.add_argument('--epochs', type=int, default=ABLATION_EPOCHS,
                        help='training epochs per configuration with --train')
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    observed, complete = heldout_set(args.seed, args.maps)
    rows = []
    runs = [(config, False) for config in CONFIGS] + ([] if args.train else [('8-32', True)])
    for config, production in runs:
        if args.train:
            model, record = train(TrainSettings(config=config, epochs=args.epochs))
            source = f"trained here: {record['steps']} steps, {record['minutes']:.1f} min"
        else:
            source = str(default_weights(config, ablation=not production))
            model = load_model(source)
        torch.set_num_threads(1)
        metrics = score(model, observed, complete, progress=True)
        times = timing_summary(inference_times_ms(model, runs=args.runs))
        rows.append({'config': config, 'budget': 'production' if production else 'ablation',
                     'parameters': parameter_count(model),
                     'paper_parameters': PAPER_PARAMETERS[config], **times, **metrics,
                     'paper_mse': PAPER_MSE[config], 'weights': source,
                     'heldout_seed': args.seed, 'heldout_maps': args.maps})
    with open(args.out / 'ablation.json', 'w', encoding='utf-8') as stream:
        json.dump(rows, stream, indent=2)
        stream.write('\n')
    table = markdown_table(rows)
    (args.out / 'ablation.md').write_text(table, encoding='utf-8')
    print(table)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

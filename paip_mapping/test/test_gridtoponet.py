"""GridTopoNet: shapes, range, padding, the fast predictor, training, and the shipped weights."""
import numpy as np
import pytest
import torch

from paip_mapping.evaluate import heldout_set, score
from paip_mapping.gridtoponet import (GridTopoNet, GridTopoNetConfig, padding_for,
                                      parameter_count)
from paip_mapping.inference import Predictor, default_weights, load_model, save_weights
from paip_mapping.map_generator import map_rng, random_batch
from paip_mapping.train import TrainSettings, train

torch.set_num_threads(1)


@pytest.mark.parametrize('size', [(100, 100), (64, 64), (37, 53)])
def test_output_has_the_input_size_and_is_a_probability(size):
    torch.manual_seed(0)
    model = GridTopoNet().eval()
    x = (torch.rand((2, 1) + size) < 0.1).float()
    with torch.no_grad():
        y = model(x)
    assert y.shape == x.shape
    assert float(y.min()) >= 0.0 and float(y.max()) <= 1.0


def test_padding_to_a_multiple_of_eight_is_symmetric():
    assert padding_for(100) == (2, 2)
    assert padding_for(104) == (0, 0)
    assert padding_for(101) == (1, 2)


def test_parameter_counts_of_the_three_configurations():
    # The paper's text (3 BN encoder levels, dilated bottleneck, 3 decoders): more than Table I,
    # whose counts belong to the authors' smaller public-code network (docs/architecture.md).
    counts = {c: parameter_count(GridTopoNet(GridTopoNetConfig.parse(c)))
              for c in ('4-16', '8-32', '16-64')}
    assert counts == {'4-16': 22533, '8-32': 89289, '16-64': 355473}


def test_predictor_matches_the_eager_network_and_follows_a_size_change():
    torch.manual_seed(1)
    model = GridTopoNet().eval()
    predictor = Predictor(model, threads=1)
    for shape in ((100, 100), (48, 40)):
        grid = np.where(np.random.default_rng(0).random(shape) < 0.05, 100, -1).astype(np.int8)
        with torch.no_grad():
            eager = model(torch.from_numpy((grid == 100).astype(np.float32))[None, None])[0, 0]
        fast = predictor.predict(grid)
        assert fast.shape == shape
        np.testing.assert_allclose(fast, eager.numpy(), atol=1e-4)


def test_training_on_a_tiny_set_lowers_the_loss():
    torch.manual_seed(0)
    x, y = (torch.from_numpy(a) for a in random_batch(map_rng(0, 9), 6, size=32))
    model = GridTopoNet(GridTopoNetConfig(4, 16))
    optimiser = torch.optim.Adam(model.parameters(), lr=3e-3)
    losses = []
    for _ in range(30):
        loss = torch.nn.functional.mse_loss(model(x), y)
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        losses.append(loss.item())
    assert np.mean(losses[-5:]) < 0.5 * np.mean(losses[:5])


def test_trainer_runs_end_to_end_and_weights_round_trip(tmp_path):
    settings = TrainSettings(config='4-16', epochs=2, steps_per_epoch=4, batch=4, crop=32,
                             validation_maps=4, seed=3)
    model, record = train(settings, progress=False)
    assert record['steps'] == 8 and record['samples'] == 32
    assert 0.0 <= record['validation']['mse'] <= 1.0
    path = tmp_path / 'w.pt'
    save_weights(model, path, record)
    loaded = load_model(path)
    x = torch.from_numpy(random_batch(map_rng(1, 9), 2)[0])
    with torch.no_grad():
        np.testing.assert_allclose(loaded(x).numpy(), model(x).numpy(), atol=2e-2)
    assert (tmp_path / 'w.json').is_file()


@pytest.mark.parametrize('config', ['4-16', '8-32', '16-64'])
def test_shipped_weights_load(config):
    model = load_model(default_weights(config))
    assert model.config == GridTopoNetConfig.parse(config)


def test_shipped_8_32_weights_meet_the_papers_mse_on_fresh_maps():
    observed, complete = heldout_set(seed=123, maps=40)
    metrics = score(load_model(default_weights('8-32')), observed, complete)
    assert metrics['mse'] <= 0.0284
    baseline = float(np.mean((observed - complete) ** 2))  # "predict only what was seen"
    assert metrics['mse'] < 0.5 * baseline
    assert metrics['iou'] > 0.6


def test_training_is_reproducible_from_the_seed():
    settings = TrainSettings(config='4-16', epochs=1, steps_per_epoch=3, batch=2, crop=32,
                             validation_maps=2, seed=11)
    a, record_a = train(settings, progress=False)
    b, record_b = train(settings, progress=False)
    assert record_a['validation'] == record_b['validation']
    for (name, x), y in zip(a.state_dict().items(), b.state_dict().values()):
        assert torch.equal(x, y), name

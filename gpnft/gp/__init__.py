"""Offline Gaussian process: data by Algorithm 1, training, pickle-free model files, fast prediction."""

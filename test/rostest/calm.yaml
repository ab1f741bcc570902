# A windless paper_sim for tests that check motion against commands.
name: calm
seed: 3
start: {distance_to_hub: 10.0}
wind: {speed: 0.0, gust_std: 0.0}

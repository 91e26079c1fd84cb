"""MuJoCo only: scene assembly, the gauze sheet and its cutting, pinch points, arms."""

"""The sub-commands of `bob-sim`, one module each."""

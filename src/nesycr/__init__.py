"""NeSyCR: cross-domain demo-to-code via neurosymbolic counterfactual reasoning."""

__version__ = "0.1.0"

"""The reading-robustness study: designs over the papers' reading options, their scores, the pipeline."""

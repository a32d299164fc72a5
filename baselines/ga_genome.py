"""The GA controller's shipped chromosome, written by
``benchmark train-ga --seed 1 --population 30 --generations 40``; do not edit.

Training scenes (best fitness 1.029542):

- cluttered/clutter-obstacles10-s1.yaml
- cluttered/clutter-obstacles20-s2.yaml
- thick/block-thickness1.0-s1.yaml
- narrow/passage-width3.0-robotsquare-s1.yaml
"""

FITNESS = 1.0295419426821362
GENOME = (
    0, 0, 1, 3, 2, 6, 4,
    2, 0, 6, 6, 6, 0, 0,
    0, 0, 0, 6, 0, 0, 0,
    0, 0, 2, 0, 0, 0, 0,
    0, 0, 4, 0, 0, 0, 1,
    1, 0, 0, 2, 2, 2, 2,
    0, 2, 0, 0, 5, 5, 0,
    1, 0, 2, 2, 1, 6, 0,
)

"""The segmentation level flags shared by `meshseg segment`, `evaluate` and `batch`."""


def level_options(args):
    """--threshold T alone segments at T; without it the level is chosen automatically
    (segmentation level_thresholds); --levels N overrides either; --thesis runs SPEC 4.1 alone."""
    options = {}
    if args.threshold is not None:
        options.update(threshold=args.threshold, levels=1)
    if args.levels is not None:
        options["levels"] = args.levels
    if args.thesis:
        options["thesis_pipeline"] = True
    return options


def add_level_arguments(p):
    """--threshold, --levels and --thesis, their help from the C++ options."""
    from .segmentation import segmentation_option_defaults, segmentation_option_help

    defaults, help_of = segmentation_option_defaults(), segmentation_option_help()
    p.add_argument("--threshold", type=float,
                   help="fixed H threshold (lower = more segments; default: chosen automatically)")
    p.add_argument("--levels", type=int,
                   help=help_of["levels"].split("; default")[0] +
                   f" (default: {defaults['levels']}, or 1 with --threshold)")
    p.add_argument("--thesis", action="store_true", help=help_of["thesis_pipeline"])

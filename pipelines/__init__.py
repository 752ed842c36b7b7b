"""The stages of the `tdex` command: each parses its options, calls the library, reports.

Stages import the library lazily so that `tdex --help` and worker processes start fast.
"""

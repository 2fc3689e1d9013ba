# Shared head of every pipeline .mk: strict bash recipes, no half-written targets, intermediate
# states kept; where the project and its tools are. Include it first (EXP may be set before).
SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
.DELETE_ON_ERROR:
.SECONDARY:
.SUFFIXES:

PIPE_DIR := $(dir $(lastword $(MAKEFILE_LIST)))
ROOT := $(abspath $(PIPE_DIR)/..)
BIN  ?= $(ROOT)/bin
EXP  ?= $(ROOT)/data/default

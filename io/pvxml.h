// Bruker PrairieView PVXML: a PVScan XML file whose Sequence and Frame elements point at
// one TIFF per plane and channel (File channel="1" filename="..._Ch1_000001.ome.tif"),
// relative to the XML's folder.
//
// Layout: each Sequence is a time point and its Frames are z planes, except a single
// Sequence whose frames share one z position (a "TSeries Timed Element"), whose frames
// are time points. Channels are the File elements' channel numbers, in increasing order.
// Spacing: micronsPerPixel XAxis and YAxis from the PVStateShard (the file's, a
// sequence's or a frame's, nearest wins); z from the frames' positionCurrent ZAxis
// (summed over its subindexed devices): the mean step between the first and the last
// plane, else micronsPerPixel ZAxis. Both the 5.x form (PVStateValue with IndexedValue
// and SubindexedValues) and the 4.x form (Key key="micronsPerPixel_XAxis") are read.
//
// Every plane must be a one-page TIFF of the first plane's size and type; planes that are
// missing from the XML's grid (a channel absent in one frame) or from the folder are
// errors naming the plane.
#pragma once

#include <string>

#include "core/dataset.h"
#include "io/format.h"

namespace fluoray {

Dataset ReadPvxml(const std::string &path, const ReadOptions &options = {});

}  // namespace fluoray

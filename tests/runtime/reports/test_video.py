"""The video has the frames written, at the size of the first frame, with the inset on top."""

import cv2
import numpy as np

from runtime.reports.video import VideoWriter, compose_inset


def test_frames_are_encoded(tmp_path):
    path = tmp_path / "video.mp4"
    with VideoWriter(path, fps=30) as video:
        for k in range(12):
            video.add(np.full((240, 320, 3), 10 * k, np.uint8))
    capture = cv2.VideoCapture(str(path))
    assert capture.get(cv2.CAP_PROP_FRAME_COUNT) == 12
    assert (capture.get(cv2.CAP_PROP_FRAME_WIDTH), capture.get(cv2.CAP_PROP_FRAME_HEIGHT)) == (
        320,
        240,
    )


def test_inset_goes_top_right_and_keeps_the_main_image_elsewhere():
    main = np.zeros((240, 320, 3), np.uint8)
    inset = np.full((120, 160, 3), (255, 0, 0), np.uint8)
    out = compose_inset(main, inset, scale=0.25)
    assert out[20, 300].tolist() == [255, 0, 0]
    assert out[200, 20].tolist() == [0, 0, 0]
    assert main.max() == 0  # the input is not modified

<?xml version="1.0" encoding="UTF-8" ?>
<!-- The HoloNav package for Pepper (qipkg layout: ./run package builds build/holonav-<version>.pkg).
     Paths are relative to the package's root (this folder, with holonav.pml). The service starts
     with NAOqi (autorun), connects to it and registers "HoloNav"; the behaviors call it. -->
<package version="0.2.0" uuid="holonav">
    <names>
        <name lang="en_US">HoloNav</name>
        <name lang="ja_JP">HoloNav</name>
    </names>
    <supportedLanguages>
        <language>en_US</language>
        <language>ja_JP</language>
    </supportedLanguages>
    <descriptionLanguages>
        <language>en_US</language>
        <language>ja_JP</language>
    </descriptionLanguages>
    <descriptions>
        <description lang="en_US">Indoor navigation with a HoloLens on Pepper's head: calibration, localization, alignment to a floor map, planning and driving.</description>
        <description lang="ja_JP">Pepperの頭に載せたHoloLensによる屋内ナビゲーション：キャリブレーション、自己位置推定、フロアマップへの位置合わせ、経路計画と走行。</description>
    </descriptions>
    <contents>
        <behaviorContent path="behaviors/calibrate-head">
            <userRequestable />
            <nature>interactive</nature>
            <names>
                <name lang="en_US">Calibrate head</name>
                <name lang="ja_JP">頭のキャリブレーション</name>
            </names>
            <triggerSentences>
                <sentence lang="en_US">calibrate the hololens</sentence>
                <sentence lang="en_US">calibrate your head</sentence>
                <sentence lang="ja_JP">ホロレンズをキャリブレーションして</sentence>
            </triggerSentences>
            <loadingResponses>
                <sentence lang="en_US">Let me calibrate.</sentence>
                <sentence lang="ja_JP">キャリブレーションします</sentence>
            </loadingResponses>
        </behaviorContent>
        <behaviorContent path="behaviors/calibrate-base">
            <userRequestable />
            <nature>interactive</nature>
            <names>
                <name lang="en_US">Calibrate base</name>
                <name lang="ja_JP">台車のキャリブレーション</name>
            </names>
            <triggerSentences>
                <sentence lang="en_US">calibrate the hololens with the wheels</sentence>
                <sentence lang="ja_JP">車輪でキャリブレーションして</sentence>
            </triggerSentences>
            <loadingResponses>
                <sentence lang="en_US">Please keep clear, I will move.</sentence>
                <sentence lang="ja_JP">動きますので離れてください</sentence>
            </loadingResponses>
        </behaviorContent>
        <behaviorContent path="behaviors/navigate">
            <userRequestable />
            <nature>interactive</nature>
            <names>
                <name lang="en_US">Navigate</name>
                <name lang="ja_JP">ナビゲーション</name>
            </names>
            <triggerSentences>
                <sentence lang="en_US">take me there</sentence>
                <sentence lang="en_US">start navigation</sentence>
                <sentence lang="ja_JP">案内して</sentence>
            </triggerSentences>
            <loadingResponses>
                <sentence lang="en_US">Where shall I go?</sentence>
                <sentence lang="ja_JP">どこへ行きますか</sentence>
            </loadingResponses>
        </behaviorContent>
    </contents>
    <requirements>
        <naoqiRequirement minVersion="2.5" />
        <robotRequirement model="JULIETTE_Y20" />
    </requirements>
    <services>
        <service name="holonav" autorun="true" execStart="./bin/holonav --robot tcp://127.0.0.1:9559 --config holonav.json" />
    </services>
    <executableFiles>
        <file path="bin/holonav" />
    </executableFiles>
</package>
